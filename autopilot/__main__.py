import sys

from autopilot.sitl.cli import main

sys.exit(main())
