"""Static alignment: the attitude and gyro bias of a vehicle at rest, from averaged IMU samples.

Owns: the sums over the first ``init_time_s`` of samples (accelerometer and gyro, and the
magnetometer when fresh) and, once that much sample time has passed, q_WB from the mean
vectors, with the mean rate as the gyro bias if the vehicle was still. Both sensor
estimators (complementary.py, eskf.py) start from it.
Frames: FRD body, NED world; SI units. Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.estimation.attitude import attitude_from_vectors
from autopilot.estimation.config import EstimatorConfig
from autopilot.topics import SensorSample
from mqshared.rotations import Quat, Vec3


@dataclass(frozen=True)
class Alignment:
    q_WB: Quat
    gyro_bias_B_rad_s: Vec3 | None      # None: not still, so the filter learns the bias in flight
    has_mag: bool                       # a magnetometer sample set the heading


class StaticAlignment:
    """Feed ``add`` every sample from the start; it returns the Alignment once, when done."""

    def __init__(self):
        self.reset()

    def reset(self) -> None:
        self._sums = [0.0] * 9          # accel xyz, gyro xyz, mag xyz
        self._n = 0
        self._mag_n = 0
        self._t_s = 0.0

    def add(self, s: SensorSample, dt_s: float, config: EstimatorConfig) -> Alignment | None:
        sums = self._sums
        for i, v in enumerate(s.accel_B_m_s2 + s.gyro_B_rad_s):
            sums[i] += v
        self._n += 1
        if s.mag_fresh:
            for i, v in enumerate(s.mag_B_gauss):
                sums[6 + i] += v
            self._mag_n += 1
        self._t_s += dt_s
        if self._t_s < config.init_time_s:
            return None
        n = self._n
        f_B = (sums[0] / n, sums[1] / n, sums[2] / n)
        gyro_B = (sums[3] / n, sums[4] / n, sums[5] / n)
        m = self._mag_n
        m_B = (sums[6] / m, sums[7] / m, sums[8] / m) if m else None
        q = attitude_from_vectors(f_B, m_B, math.radians(config.mag_declination_deg))
        g = config.gravity_m_s2
        # Still: |f| within 5 % of g and a mean rate no real gyro bias reaches. Only then
        # is the mean rate the bias; otherwise the filter learns it in flight.
        still = abs(math.sqrt(sum(v * v for v in f_B)) - g) < 0.05 * g and \
            math.sqrt(sum(v * v for v in gyro_B)) < config.gyro_bias_max_rad_s
        return Alignment(q, gyro_B if still else None, m > 0)
