"""``python -m hexapod.server``: the console server."""

import sys

from hexapod.server.app import main

sys.exit(main())
