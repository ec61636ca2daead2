import os
import sys

# The emulator's matrices have a few rows, too few for OpenBLAS's worker threads to pay: they
# only add hand-offs (measured at start-up on the loaded 2-core machine: 10-20 ms per small
# triangular solve in the designs, 0.1-0.3 s in all; the results are the same bits). Set
# before numpy loads; a setting of the user's own wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from autopilot.sitl.cli import main  # noqa: E402

sys.exit(main())
