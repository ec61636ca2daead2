"""CSV flight log sink: truth, estimate and their difference at 10 Hz of sim time, for any
vehicle with `truth_pose()` and `estimation_error()`. It only observes. Rows are flushed every
second of sim time and on close, so a killed run loses at
most the last second."""

from __future__ import annotations

import csv
import math

from autopilot.frames import geodetic_to_ne, ned_to_geodetic

COLUMNS = (
    "time_s",
    "mode",
    "armed",
    "true_n_m",
    "true_e_m",
    "true_alt_m",
    "est_n_m",
    "est_e_m",
    "est_alt_m",
    "err_horiz_m",
    "err_vert_m",
    "err_att_deg",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
)


class FlightLog:
    RATE_HZ = 10

    def __init__(self, vehicle, path: str) -> None:
        self.v = vehicle
        self.fh = open(path, "w", newline="", encoding="utf-8")
        self.w = csv.writer(self.fh)
        self.w.writerow(COLUMNS + tuple(f"m{i + 1}" for i in range(len(vehicle.stack.outputs))))
        self._rows = 0

    def __call__(self, now_us: int) -> None:
        v, c = self.v, self.v.stack
        e = c.est
        n, east, up, r, p, y = v.truth_pose()
        home = v.home
        est_n = est_e = est_alt = float("nan")
        if e.origin is not None:
            lat, lon, alt = ned_to_geodetic(*e.origin, *e.pos_ned_m)
            est_n, est_e = geodetic_to_ne(home[0], home[1], lat, lon)
            est_alt = alt - home[2]
        err = v.estimation_error() or (math.nan, math.nan, math.nan)
        self.w.writerow(
            [
                f"{now_us * 1e-6:.3f}",
                c.mode.name,
                int(c.armed),
                f"{n:.3f}",
                f"{east:.3f}",
                f"{up:.3f}",
                f"{est_n:.3f}",
                f"{est_e:.3f}",
                f"{est_alt:.3f}",
                f"{err[0]:.3f}",
                f"{err[1]:.3f}",
                f"{math.degrees(err[2]):.3f}",
                f"{math.degrees(r):.2f}",
                f"{math.degrees(p):.2f}",
                f"{math.degrees(y):.2f}",
                *(f"{o:.4f}" for o in c.outputs),
            ]
        )
        self._rows += 1
        if self._rows % self.RATE_HZ == 0:
            self.fh.flush()

    def close(self) -> None:
        self.fh.flush()
        self.fh.close()
