"""``python -m server``: the console server."""

import sys

from server.app import main

sys.exit(main())
