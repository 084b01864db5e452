"""Helpers every controller shares: gain metadata, the nominal model, heading-frame errors.

Owns:
- ``gain(...)``: a dataclass field whose metadata makes it a MAVLink parameter
  (mqshared.params.specs_from_dataclass) and bounds-checks it on load
  (mqshared.strict_yaml);
- ``Nominal``: the numbers a controller takes from the autopilot's NOMINAL
  airframe (never the plant's);
- ``tracking_errors``: position/velocity errors and reference accelerations
  rotated into the heading frame (NED rotated by -psi: forward, right, down),
  where near hover x_h'' ~ -g theta and y_h'' ~ +g phi (DESIGN 4, errata 1, 3);
- ``thrust_and_tilt``: the underactuated cascade's map from a desired
  acceleration (heading frame) to U1 and roll/pitch setpoints, tilt-limited;
- ``bounded_rate_accel``: the envelope AT2FBC flies with, for any controller's tilt
  channels: a rate setpoint from the angle error clipped to +-rate_max, then a stiff
  rate loop (what the 0.02 N m left after Task 1's faults can stop);
- ``Integrator``: a clamped integral of an error (z, psi), for the bounded baselines;
- ``wrap_pi`` (re-exported from mqshared.rotations) for yaw errors.

Frames: NED world, heading frame = NED rotated about z by psi, FRD body.
Units: SI. Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from mqshared.airframe import Airframe
from mqshared.rotations import wrap_pi


def gain(param: str, lo: float, hi: float, unit: str, doc: str, default: float | None = None):
    """A gain field that is also a MAVLink parameter ``param`` (required unless ``default``)."""
    if len(param) > 16:
        raise ValueError(f"parameter id {param!r} is longer than 16 characters")
    meta = {"param": param, "min": lo, "max": hi, "unit": unit, "doc": doc}
    return field(metadata=meta) if default is None else field(default=default, metadata=meta)


def bounded_rate_accel(e: float, de: float, angle_gain: float, rate_max: float, rate_gain: float) -> float:
    """Angular acceleration demand: rate setpoint -angle_gain e within +-rate_max, tracked at rate_gain."""
    r = -angle_gain * e
    r = rate_max if r > rate_max else -rate_max if r < -rate_max else r
    return -rate_gain * (de - r)


class Integrator:
    """The integral of an error, clamped to +-limit (anti-windup); reset() to zero."""

    def __init__(self, limit: float):
        self.limit = limit
        self.value = 0.0

    def step(self, error: float, dt_s: float) -> float:
        v = self.value + error * dt_s
        self.value = self.limit if v > self.limit else -self.limit if v < -self.limit else v
        return self.value

    def reset(self) -> None:
        self.value = 0.0


@dataclass(frozen=True, slots=True)
class Nominal:
    """Nominal rigid-body numbers from the autopilot's airframe model."""

    mass_kg: float
    gravity_m_s2: float
    inertia_kg_m2: tuple[float, float, float]
    linear_drag_n_s_m: tuple[float, float, float]
    angular_drag_n_m_s_rad: tuple[float, float, float]

    @classmethod
    def from_airframe(cls, af: Airframe) -> "Nominal":
        return cls(af.mass_kg, af.gravity_m_s2, tuple(af.inertia_kg_m2),
                   tuple(af.linear_drag_n_s_m), tuple(af.angular_drag_n_m_s_rad))


def tracking_errors(est, ref):
    """Errors (actual - desired) in the heading frame of the measured yaw.

    Returns (e, de, a_ref) as 3-tuples (forward, right, down): position error,
    velocity error, and the reference acceleration, all rotated by -psi.
    """
    psi = est.euler_rad[2]
    c, s = math.cos(psi), math.sin(psi)
    px, py, pz = est.p_W_m
    rx, ry, rz = ref.p_W_m
    vx, vy, vz = est.v_W_m_s
    wx, wy, wz = ref.v_W_m_s
    ax, ay, az = ref.a_W_m_s2
    ex, ey = px - rx, py - ry
    dx, dy = vx - wx, vy - wy
    return ((c * ex + s * ey, -s * ex + c * ey, pz - rz),
            (c * dx + s * dy, -s * dx + c * dy, vz - wz),
            (c * ax + s * ay, -s * ax + c * ay, az))


def velocity_heading(est):
    """Measured velocity in the heading frame (forward, right, down)."""
    psi = est.euler_rad[2]
    c, s = math.cos(psi), math.sin(psi)
    vx, vy, vz = est.v_W_m_s
    return c * vx + s * vy, -s * vx + c * vy, vz


def thrust_and_tilt(acc_f: float, acc_r: float, acc_d: float, mass_kg: float, g: float,
                    tilt_max_rad: float, thrust_min_n: float):
    """(U1, phi_d, theta_d) that give the acceleration (forward, right, down) in NED.

    The specific force needed is a - g e_z = -(U1/m) R e_z; in the heading frame
    -R e_z = (-cos phi sin theta, sin phi, -cos phi cos theta). The vertical
    part is kept at least thrust_min_n / m upward, and the horizontal part is
    scaled down so the tilt stays within tilt_max_rad (altitude before
    horizontal position, as PX4's thrust-vector limiting).
    """
    up = max(g - acc_d, thrust_min_n / mass_kg)
    horiz = math.hypot(acc_f, acc_r)
    lim = up * math.tan(tilt_max_rad)
    if horiz > lim:
        k = lim / horiz
        acc_f, acc_r = acc_f * k, acc_r * k
    total = math.sqrt(acc_f * acc_f + acc_r * acc_r + up * up)
    phi = math.asin(max(-1.0, min(1.0, acc_r / total)))
    theta = math.atan2(-acc_f, up)
    return mass_kg * total, phi, theta


__all__ = ["Integrator", "Nominal", "bounded_rate_accel", "gain", "tracking_errors", "velocity_heading",
           "thrust_and_tilt", "wrap_pi"]
