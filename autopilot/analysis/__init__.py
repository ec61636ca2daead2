"""Offline analysis shared by the seed studies (step-response metrics, the quadcopter's
PID-vs-LQR comparison); each vehicle's own study is `autopilot/vehicles/<v>/study.py`."""
