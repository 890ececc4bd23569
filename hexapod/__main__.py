"""``python -m hexapod`` is the ``hexapod`` command."""

import sys

from hexapod.cli import main

sys.exit(main())
