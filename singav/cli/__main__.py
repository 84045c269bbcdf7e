"""``python -m singav.cli``: the ``singav`` command."""

import sys

from singav.cli import main

sys.exit(main())
