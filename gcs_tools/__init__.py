"""Ground-station tools for an ArduPilot-compatible vehicle over MAVLink 2.

Run as ``python -m gcs_tools SUBCOMMAND ...``; see :mod:`gcs_tools.cli`.
"""

import os

# pymavlink picks the wire protocol when mavutil is first imported.
os.environ["MAVLINK20"] = "1"

__all__ = ["__version__"]
__version__ = "0.1.0"
