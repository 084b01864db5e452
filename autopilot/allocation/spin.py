"""Allocation for the relaxed (spinning) hover: one peripheral pair, the coaxial pair, no yaw hold.

Owns: the map from a Wrench to rotor speed commands when the vehicle spins
(autopilot/control/spin.py), for the effectiveness k_i = 1 - beta_i the autopilot
believes (its FDI estimate). It is the trim rule of mqshared/relaxed_hover.py with
the torque added, through the rows of Eq. (3) scaled by k_i:
- the usable opposite peripheral pair (1, 3 for roll, or 2, 4 for pitch) keeps the
  sum of its thrusts at the trim value 2 t and splits it for the torque,
  t_plus - t_minus = torque / l, each within [0, 2 t] (so |torque| <= 2 l t);
- the other pair is switched off (its lost rotor and the partner, whose thrust
  alone would be a torque no rotor can cancel);
- the coaxial pair gives the rest of the thrust with its sum and the yaw torque
  (less the peripherals' reaction torque) with its difference; when a rotor of
  it would leave [0, W_max^2], yaw yields to thrust.
Squared speeds are in the allocator's thrust space y_i = k_i W_i^2 and divided by
k_i at the end (a rotor with k_i = 0 is commanded to 0).

Plain floats, runs every control step. Assumes the peripheral rotors share (Kt, Kd)
and the pair (K't, K'd), as autopilot/allocation does. Frames FRD. Units SI.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math

from autopilot.allocation import Allocation
from autopilot.topics import Wrench
from mqshared.airframe import YAW_SIGN, Airframe
from mqshared.relaxed_hover import PAIR_AXIS, PAIRS, pair_thrust_n


class SpinAllocator:
    """Wrench -> rotor speeds with one usable peripheral pair (see the module docstring)."""

    def __init__(self, airframe: Airframe, k, axis: str):
        r = airframe.rotors
        kt, kd = r.thrust_coeff_n_s2, r.drag_torque_coeff_n_m_s2
        if len(set(kt[:4])) != 1 or len(set(kd[:4])) != 1 or kt[4] != kt[5] or kd[4] != kd[5]:
            raise ValueError("spin allocator: peripheral rotors must share Kt, Kd and the pair K't, K'd")
        if axis not in PAIR_AXIS:
            raise ValueError(f"spin allocator: axis {axis!r} is not roll or pitch")
        k = tuple(float(v) for v in k)
        if len(k) != 6 or not all(0.0 <= v <= 1.0 for v in k):
            raise ValueError(f"spin allocator: effectiveness needs 6 values in [0, 1], got {k!r}")
        self.axis = axis
        self.k = k
        self._plus, self._minus = PAIRS[PAIR_AXIS.index(axis)]
        self.pair_thrust_n = t = pair_thrust_n(airframe, k, (self._plus, self._minus))
        if t <= 0.0:
            raise ValueError(f"spin allocator: the {axis} pair has a lost rotor")
        self._kt, self._kd, self._ktc, self._kdc = kt[0], kd[0], kt[4], kd[4]
        self._l = airframe.arm_length_m
        self.torque_max_nm = 2.0 * self._l * t
        self._wmax = tuple(float(w) for w in r.speed_max_rad_s)
        self._xmax = tuple(w * w for w in self._wmax)
        self._ymax5, self._ymax6 = k[4] * self._xmax[4], k[5] * self._xmax[5]
        if YAW_SIGN[4] != 1.0 or YAW_SIGN[5] != -1.0:
            raise ValueError("spin allocator: expects rotor 5's reaction torque along +z_B, rotor 6's along -z_B")
        self._model = (self._kt, self._kd, self._ktc, self._kdc, self._l * self._kt,
                       tuple(x * (1.0 - 1e-9) for x in self._xmax), k)

    def allocate(self, wrench: Wrench) -> Allocation:
        t = self.pair_thrust_n
        torque = wrench.roll_nm if self.axis == "roll" else wrench.pitch_nm
        half = 0.5 * torque / self._l
        half = t if half > t else -t if half < -t else half
        y = [0.0] * 6                                    # k_i W_i^2 (thrust space)
        y[self._plus], y[self._minus] = (t + half) / self._kt, (t - half) / self._kt
        periph_thrust = self._kt * (y[self._plus] + y[self._minus])
        periph_yaw = self._kd * (YAW_SIGN[self._plus] * y[self._plus] + YAW_SIGN[self._minus] * y[self._minus])
        s = (wrench.thrust_n - periph_thrust) / self._ktc          # y5 + y6
        top = self._ymax5 + self._ymax6
        s = 0.0 if s < 0.0 else top if s > top else s
        d = (wrench.yaw_nm - periph_yaw) / self._kdc               # y5 - y6
        # both within range: |d| <= s and the larger of (s +- d) / 2 below its maximum
        d_hi = min(s, 2.0 * self._ymax5 - s)
        d_lo = max(-s, s - 2.0 * self._ymax6)
        d = d_lo if d < d_lo else d_hi if d > d_hi else d
        y[4], y[5] = 0.5 * (s + d), 0.5 * (s - d)
        x = tuple(0.0 if k == 0.0 else min(max(v / k, 0.0), m) for v, k, m in zip(y, self.k, self._xmax))
        w = tuple(math.sqrt(v) for v in x)
        return Allocation(w, tuple(wi / m for wi, m in zip(w, self._wmax)), x, wrench, self._model)
