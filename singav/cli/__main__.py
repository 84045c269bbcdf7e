"""``python -m singav.cli``: the ``singav`` command line."""

import sys

from singav.cli import main

sys.exit(main())
