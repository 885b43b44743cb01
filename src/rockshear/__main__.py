"""``python -m rockshear``: the same command line as ``rockshear``."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
