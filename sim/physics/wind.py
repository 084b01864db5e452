"""Wind: a steady wind plus Dryden turbulence, the air velocity the rigid plant's drag sees.

Owns: the air velocity v_air_W (NED, m/s) at the vehicle, advanced once per
HIL period. Parameters follow ArduPilot's SITL (SIM_WIND_SPD, SIM_WIND_DIR,
SIM_WIND_TURB): ``speed_m_s`` of the steady wind, ``direction_deg`` the
direction it blows FROM (0 = from the north, 90 = from the east, as a METAR),
``turbulence_m_s`` the 1-sigma of the horizontal gust components.

Turbulence: the Dryden spectra's first-order form filters (MIL-F-8785C, low
altitude), one per axis, driven by white noise from a seeded numpy Generator
and discretised exactly for a fixed period h:
  x' = -(V/L) x + sigma sqrt(2 V / L) w  ->  x_{k+1} = a x_k + sigma sqrt(1 - a^2) n_k,
a = exp(-V h / L). Scales at the altitude the tasks fly (h ~ 3 m = 10 ft):
L_u = L_v = h / (0.177 + 0.000823 h)^1.2 = 23 m, L_w = h = 3 m, and
sigma_w = sigma_u (0.177 + 0.000823 h)^0.4 = sigma_u / 1.96 (h in feet in the
standard's formulas). V is the mean wind speed with a 1 m/s floor (a hovering
vehicle in still air still sees gusts decorrelate). The longitudinal first-order
filter is used on every axis (the lateral/vertical spectra are second order in
the standard): the variances and correlation lengths match, the spectral
slope above the break does not.

Randomness: only the Generator given (its own stream, so turning turbulence on
changes no sensor noise); turbulence 0 draws nothing. Units SI.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math

import numpy as np

L_HORIZONTAL_M = 23.0
L_VERTICAL_M = 3.0
SIGMA_VERTICAL_RATIO = 1.0 / 1.96
_V_FLOOR_M_S = 1.0


def steady_wind_W(speed_m_s: float, direction_deg: float) -> tuple[float, float, float]:
    """The air velocity (NED, m/s) of a wind of ``speed_m_s`` blowing FROM ``direction_deg``."""
    d = math.radians(direction_deg)
    return (-speed_m_s * math.cos(d), -speed_m_s * math.sin(d), 0.0)


class Wind:
    """Steady wind + Dryden gusts, stepped with a fixed period ``period_s``."""

    def __init__(self, rng: np.random.Generator, period_s: float):
        if not period_s > 0.0:
            raise ValueError(f"wind: period_s must be > 0, got {period_s!r}")
        self._rng = rng
        self._h = float(period_s)
        self._gust = [0.0, 0.0, 0.0]
        self.set(0.0, 0.0, 0.0)

    def set(self, speed_m_s: float, direction_deg: float, turbulence_m_s: float) -> None:
        for name, v in (("speed_m_s", speed_m_s), ("turbulence_m_s", turbulence_m_s)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise ValueError(f"wind: {name} must be a finite number >= 0, got {v!r}")
        if not math.isfinite(direction_deg):
            raise ValueError(f"wind: direction_deg must be finite, got {direction_deg!r}")
        self.speed_m_s, self.direction_deg, self.turbulence_m_s = float(speed_m_s), float(direction_deg), \
            float(turbulence_m_s)
        self._steady = steady_wind_W(self.speed_m_s, self.direction_deg)
        v = max(self.speed_m_s, _V_FLOOR_M_S)
        a_h = math.exp(-v * self._h / L_HORIZONTAL_M)
        a_v = math.exp(-v * self._h / L_VERTICAL_M)
        s_h = self.turbulence_m_s
        s_v = s_h * SIGMA_VERTICAL_RATIO
        self._a = (a_h, a_h, a_v)
        self._b = (s_h * math.sqrt(1.0 - a_h * a_h), s_h * math.sqrt(1.0 - a_h * a_h),
                   s_v * math.sqrt(1.0 - a_v * a_v))
        if s_h == 0.0:
            self._gust = [0.0, 0.0, 0.0]

    @property
    def active(self) -> bool:
        return self.speed_m_s > 0.0 or self.turbulence_m_s > 0.0

    def step(self) -> tuple[float, float, float]:
        """Advance one period; the air velocity (NED, m/s) for it."""
        if self.turbulence_m_s > 0.0:
            n0, n1, n2 = self._rng.standard_normal(3).tolist()
            g = self._gust
            a, b = self._a, self._b
            g[0] = a[0] * g[0] + b[0] * n0
            g[1] = a[1] * g[1] + b[1] * n1
            g[2] = a[2] * g[2] + b[2] * n2
        sx, sy, sz = self._steady
        g = self._gust
        return (sx + g[0], sy + g[1], sz + g[2])
