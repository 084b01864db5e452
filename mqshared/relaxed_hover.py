"""Relaxed hover (Mueller & D'Andrea 2014/2016): the spinning equilibrium and its tilt model.

Owns the physics both the feasibility tool (sim/feasibility.py) and the spin controller's
gain design share, for this airframe's layout (mqshared/airframe.py):

- ``spin_trim``: the equilibrium of a body spinning at r about a vertical body z axis
  (omega_B = (0, 0, r), thrust axis vertical). Then omega x I omega = omega x h = 0, so it
  needs U1 = m g, U2 = U3 = 0 and U4 = k6 r (the yaw torque that holds r against the
  angular drag). Rule for the rotor speeds (closed form, one answer): each opposite
  peripheral pair (1, 3) and (2, 4) gives equal thrusts at half its weaker rotor's
  maximum (the middle of its range: the most torque both ways), or is switched off
  when one of its rotors is lost (k = 0) - no roll (pitch) torque is possible then; the
  coaxial pair carries the rest of the weight and sets U4 with its differential.
- ``tilt_model``: the tilt subsystem linearised about that equilibrium, states
  (p, q, d_x, d_y, tau) - body rates, the body-frame x, y components of the desired
  thrust axis (d = R_WB^T n_des, n_des fixed in the world: d' = -omega x d) and the
  torque of the one usable axis behind the motors' first-order lag - and input the
  commanded torque. With a = (Iz - Iy) r + h_z and b = (Iz - Ix) r + h_z:
      Ix p' = U2 - k4 p - a q,   Iy q' = U3 - k5 q + b p,
      d_x' = -q + r d_y,         d_y' = p - r d_x.
  At r = 0 with pitch torque only, Ix p - h_z d_x changes only by the drag -k4 p and no
  input reaches it: rank 3 of 4 (no roll torque, no hover). Any r != 0 couples it in.

h_z = JH sum s_i W_i, the rotors' angular momentum along +z_B. Plain floats (the
controller runs these): no numpy. Frames FRD body, NED world. Units SI.
Must not: import pymavlink, sockets or clocks, read files, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from mqshared.airframe import N_ROTORS, YAW_SIGN, Airframe

# Opposite peripheral rotors as (index of the rotor whose thrust makes +torque, the other):
# U2 = l (t1 - t3), U3 = l (t4 - t2) (Eq. 3 with ROTOR_XY_UNIT).
PAIRS = ((0, 2), (3, 1))
PAIR_AXIS = ("roll", "pitch")


@dataclass(frozen=True)
class SpinTrim:
    """The relaxed-hover equilibrium at one spin rate (motors 1..6 at index 0..5)."""

    spin_rate_rad_s: float
    x_rad2_s2: tuple[float, ...]        # W_i^2
    w_rad_s: tuple[float, ...]
    h_z_kg_m2_s: float                  # JH sum s_i W_i
    yaw_torque_nm: float                # U4 = k6 r
    axes: tuple[str, ...]               # torque axes usable both ways ("roll", "pitch")


def pair_thrust_n(airframe: Airframe, k, pair: tuple[int, int]) -> float:
    """Each rotor's thrust of an opposite pair at trim: half the weaker one's maximum, 0 if one is lost."""
    r = airframe.rotors
    a, b = pair
    if k[a] <= 0.0 or k[b] <= 0.0:
        return 0.0
    return 0.5 * min(k[i] * r.thrust_coeff_n_s2[i] * r.speed_max_rad_s[i] ** 2 for i in pair)


def spin_trim(airframe: Airframe, k, spin_rate_rad_s: float) -> SpinTrim | None:
    """The equilibrium of the module docstring for effectiveness k_i = 1 - beta_i, or None when
    the coaxial pair cannot meet thrust and yaw within its limits (e.g. one of it lost)."""
    r = airframe.rotors
    kt, kd, wmax = r.thrust_coeff_n_s2, r.drag_torque_coeff_n_m_s2, r.speed_max_rad_s
    x = [0.0] * N_ROTORS
    axes = []
    for pair, axis in zip(PAIRS, PAIR_AXIS):
        t = pair_thrust_n(airframe, k, pair)
        if t > 0.0:
            axes.append(axis)
            for i in pair:
                x[i] = t / (k[i] * kt[i])
    thrust = sum(k[i] * kt[i] * x[i] for i in range(4))
    yaw = sum(YAW_SIGN[i] * k[i] * kd[i] * x[i] for i in range(4))
    u4 = airframe.angular_drag_n_m_s_rad[2] * spin_rate_rad_s
    # k5 Kt5 x5 + k6 Kt6 x6 = m g - thrust;  s5 k5 Kd5 x5 + s6 k6 Kd6 x6 = u4 - yaw
    a, b = k[4] * kt[4], k[5] * kt[5]
    c, d = YAW_SIGN[4] * k[4] * kd[4], YAW_SIGN[5] * k[5] * kd[5]
    det = a * d - b * c
    if det == 0.0:
        return None
    t_rest = airframe.mass_kg * airframe.gravity_m_s2 - thrust
    y_rest = u4 - yaw
    x[4] = (t_rest * d - b * y_rest) / det
    x[5] = (a * y_rest - c * t_rest) / det
    if not all(0.0 <= x[i] <= wmax[i] ** 2 for i in (4, 5)):
        return None
    w = tuple(math.sqrt(v) for v in x)
    h_z = airframe.rotor_inertia_kg_m2 * sum(s * wi for s, wi in zip(r.spin_sign, w))
    return SpinTrim(float(spin_rate_rad_s), tuple(x), w, h_z, u4, tuple(axes))


def spin_sign(trim: SpinTrim) -> float:
    """The better spin direction: opposite to the rotors' net momentum h_z, so the total
    angular momentum Iz r + h_z (what a torque must precess) is smaller. +1 or -1."""
    return 1.0 if trim.h_z_kg_m2_s <= 0.0 else -1.0


def tilt_model(airframe: Airframe, spin_rate_rad_s: float, h_z: float, axis: str):
    """(A, B) of the module docstring as nested tuples (5 x 5 and 5), for torque ``axis``."""
    if axis not in PAIR_AXIS:
        raise ValueError(f"tilt_model: axis {axis!r} is not roll or pitch")
    ix, iy, iz = airframe.inertia_kg_m2
    k4, k5, _ = airframe.angular_drag_n_m_s_rad
    tau = airframe.rotors.time_constant_s
    r = spin_rate_rad_s
    a = (iz - iy) * r + h_z
    b = (iz - ix) * r + h_z
    roll, pitch = (1.0 / ix, 0.0) if axis == "roll" else (0.0, 1.0 / iy)
    A = ((-k4 / ix, -a / ix, 0.0, 0.0, roll),
         (b / iy, -k5 / iy, 0.0, 0.0, pitch),
         (0.0, -1.0, 0.0, r, 0.0),
         (1.0, 0.0, -r, 0.0, 0.0),
         (0.0, 0.0, 0.0, 0.0, -1.0 / tau))
    B = (0.0, 0.0, 0.0, 0.0, 1.0 / tau)
    return A, B



def relaxed_pattern(airframe: Airframe, lost) -> tuple[float, ...] | None:
    """The rotors a relaxed hover flies with when rotors ``lost`` (indices 0..5) are gone: each lost
    peripheral rotor and its partner across off (0), the rest on (1); None unless exactly one
    peripheral pair is left and the coaxial pair can hold the equilibrium (a lost coaxial rotor:
    None, see sim/feasibility.py)."""
    off = set(lost)
    for a, b in PAIRS:
        if a in off or b in off:
            off |= {a, b}
    k = tuple(0.0 if i in off else 1.0 for i in range(N_ROTORS))
    trim = spin_trim(airframe, k, 0.0)
    return k if trim is not None and len(trim.axes) == 1 else None
