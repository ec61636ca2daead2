"""What the 747 autopilot knows, built only from sensor samples: the lateral state
[v, p, r, phi] from the rate gyro, AHRS roll and sideslip vane; heading from the AHRS;
position and ground velocity from GPS, carried forward from the fix's time stamp by its
velocity (the receiver's lag and the 5 Hz gaps)."""

from __future__ import annotations

import math

from autopilot.frames import geodetic_to_ne, ned_to_geodetic
from autopilot.hal import AirDataSample, AttitudeSample, GpsSample, ImuSample
from autopilot.vehicles.b747.laws import LateralState

GPS_TIMEOUT_S = 5.0


class B747Estimator:
    def __init__(self, home_lat_deg: float, home_lon_deg: float, alt_msl_m: float) -> None:
        self.home = (home_lat_deg, home_lon_deg)
        self.alt_msl_m = alt_msl_m
        self.p_rads = self.r_rads = 0.0
        self.roll_rad = self.heading_rad = 0.0
        self.airspeed_mps = 0.0
        self.sideslip_rad = 0.0
        self._fix: tuple[int, float, float] | None = None  # time, north, east
        self.vel_ne_mps = (0.0, 0.0)
        self.gps_fix_type = 0
        self.num_sats = 0
        self.have = {"gyro": False, "ahrs": False, "air": False}
        self._all_spoken = False  # every source has spoken (it stays so: attitude_ok)
        self.now_us = 0
        self.bad_samples = 0

    def _good(self, source: str, a: float, b: float) -> bool:
        """True (and `source` noted as having spoken) if both of a sample's values are
        finite; else the sample is counted as bad and is not to be kept."""
        if math.isfinite(a) and math.isfinite(b):
            if not self._all_spoken:
                self.have[source] = True
                self._all_spoken = all(self.have.values())
            return True
        self.bad_samples += 1
        return False

    def on_gyro(self, s: ImuSample) -> None:
        p, _q, r = s.gyro_frd_rads
        if self._good("gyro", p, r):
            self.p_rads, self.r_rads = p, r

    def on_attitude(self, s: AttitudeSample) -> None:
        if self._good("ahrs", s.roll_rad, s.heading_rad):
            self.roll_rad, self.heading_rad = s.roll_rad, s.heading_rad

    def on_air(self, s: AirDataSample) -> None:
        if self._good("air", s.airspeed_mps, s.sideslip_rad):
            self.airspeed_mps, self.sideslip_rad = s.airspeed_mps, s.sideslip_rad

    def on_gps(self, s: GpsSample) -> None:
        self.gps_fix_type, self.num_sats = s.fix_type, s.num_sats
        if s.fix_type < 3:
            return
        n, e = geodetic_to_ne(self.home[0], self.home[1], s.lat_e7 * 1e-7, s.lon_e7 * 1e-7)
        self._fix = (s.time_us, n, e)
        self.vel_ne_mps = (s.vel_ned_mps[0], s.vel_ned_mps[1])

    def tick(self, now_us: int) -> None:
        self.now_us = now_us

    # -- outputs --------------------------------------------------------------------------
    @property
    def attitude_ok(self) -> bool:
        """Every attitude source (gyro, AHRS, air data) has given a finite sample."""
        return self._all_spoken

    @property
    def position_ok(self) -> bool:
        """A fix younger than GPS_TIMEOUT_S (older ones are still carried forward, dead reckoning)."""
        return self._fix is not None and self.now_us - self._fix[0] <= GPS_TIMEOUT_S * 1e6

    def lateral(self) -> LateralState:
        """v = TAS sin(beta) from the vane, p and r from the gyro, phi from the AHRS."""
        return LateralState(self.airspeed_mps * math.sin(self.sideslip_rad), self.p_rads, self.r_rads, self.roll_rad)

    @property
    def pos_ne_m(self) -> tuple[float, float]:
        if self._fix is None:
            return (0.0, 0.0)
        t, n, e = self._fix
        dt = (self.now_us - t) * 1e-6
        return (n + self.vel_ne_mps[0] * dt, e + self.vel_ne_mps[1] * dt)

    @property
    def course_rad(self) -> float:
        vn, ve = self.vel_ne_mps
        return math.atan2(ve, vn) if math.hypot(vn, ve) > 1.0 else self.heading_rad

    @property
    def groundspeed_mps(self) -> float:
        return math.hypot(*self.vel_ne_mps)

    def lat_lon_alt(self) -> tuple[float, float, float]:
        n, e = self.pos_ne_m
        lat, lon, _ = ned_to_geodetic(self.home[0], self.home[1], 0.0, n, e, 0.0)
        return lat, lon, self.alt_msl_m
