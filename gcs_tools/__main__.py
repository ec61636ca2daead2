"""Entry point for ``python -m gcs_tools``."""

import sys

from gcs_tools.cli import main

if __name__ == "__main__":
    sys.exit(main())
