import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault("MAVLINK20", "1")
# as python -m autopilot does (autopilot/__main__.py): the matrices are too small for OpenBLAS's
# threads, which on two cores only compete with the other test worker; before numpy loads
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
