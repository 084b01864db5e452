"""Tracking metrics: one definition of IAE and max error for every runner and report.

Owns: the integral of |e| over a window for e linear between samples (the exact
integral: the trapezoid rule on |e| with every interval that changes sign split
at its zero), the peak |e| in that window, angle wrapping to [-pi, pi), the
kinematic lower bound on the roll and pitch IAE that a reference path implies,
and the Wilson score interval of a success rate (campaign statistics).
Units are the caller's (m -> m s, rad -> rad s); times in seconds.
Must not: read files, print, or know where the samples came from.
"""
from __future__ import annotations

import math

import numpy as np

from mqshared.names import AXES


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles (rad) wrapped to [-pi, pi)."""
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def integrate_abs(t: np.ndarray, e: np.ndarray, t0: float, t1: float) -> tuple[float, float]:
    """(integral of |e| over [t0, t1], max |e| there) for e linear between samples.

    The window is clipped to the samples' span; its ends are interpolated."""
    t = np.asarray(t, dtype=float)
    e = np.asarray(e, dtype=float)
    if len(t) == 0:
        return 0.0, 0.0
    t0, t1 = max(t0, float(t[0])), min(t1, float(t[-1]))
    if t1 <= t0:
        return 0.0, 0.0
    inner = (t > t0) & (t < t1)
    tt = np.concatenate(([t0], t[inner], [t1]))
    ee = np.concatenate(([np.interp(t0, t, e)], e[inner], [np.interp(t1, t, e)]))
    h = np.diff(tt)
    a, b = ee[:-1], ee[1:]
    same = a * b >= 0.0
    area_same = 0.5 * h * (np.abs(a) + np.abs(b))
    # Sign change: two triangles meeting at the zero crossing.
    denom = np.where(same, 1.0, np.abs(a) + np.abs(b))
    area_cross = 0.5 * h * (a * a + b * b) / denom
    return float(np.sum(np.where(same, area_same, area_cross))), float(np.max(np.abs(ee)))


def iae_per_axis(t: np.ndarray, errors: np.ndarray, t0: float = -math.inf,
                 t1: float = math.inf) -> tuple[dict, dict]:
    """({axis: IAE}, {axis: max |e|}) over [t0, t1] for ``errors`` N x 6 in AXES order."""
    iae, peak = {}, {}
    for k, axis in enumerate(AXES):
        iae[axis], peak[axis] = integrate_abs(t, errors[:, k], t0, t1)
    return iae, peak


def tilt_iae_lower_bound(ref_t_s, ref_p_W_m, ref_yaw_rad, t0: float, t1: float,
                         gravity_m_s2: float = 9.81) -> dict:
    """{"phi": .., "theta": ..} (rad s): what any vehicle that follows this path must integrate.

    Near hover x_h'' ~ -g theta and y_h'' ~ +g phi in the heading frame, so over [t0, t1]
    the integral of |theta| is at least the total variation of the forward reference
    velocity over g (of |phi|: the rightward one) - to first order in the tilt, with the
    altitude held; for tilts within theta_max the bound times theta_max / tan(theta_max)
    holds exactly (0.97 at 0.3 rad). Velocities are the reference's finite differences,
    rotated by its yaw; a corner on the window's edge counts whole (a causal tracking
    controller accelerates at or after a corner)."""
    t = np.asarray(ref_t_s, dtype=float)
    if len(t) < 3:
        return {"phi": 0.0, "theta": 0.0}
    p = np.asarray(ref_p_W_m, dtype=float)
    dt = np.diff(t)
    v = np.diff(p[:, :2], axis=0) / dt[:, None]
    mid = 0.5 * (t[:-1] + t[1:])
    # A corner at t0 shows as the change from the last difference wholly before it (midpoint
    # 1.5 samples back) through the one that straddles it.
    keep = (mid >= t0 - 1.5 * float(np.median(dt))) & (mid <= t1)
    yaw = np.asarray(ref_yaw_rad, dtype=float)[:-1][keep]
    c = np.array([math.cos(a) for a in yaw.tolist()])
    s = np.array([math.sin(a) for a in yaw.tolist()])
    vx, vy = v[keep, 0], v[keep, 1]
    forward, right = c * vx + s * vy, -s * vx + c * vy
    return {"phi": float(np.sum(np.abs(np.diff(right)))) / gravity_m_s2,
            "theta": float(np.sum(np.abs(np.diff(forward)))) / gravity_m_s2}


def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float | None, float | None]:
    """The Wilson score interval of a success rate (default 95 %); (None, None) for n = 0."""
    if n == 0:
        return None, None
    p = successes / n
    z2n = z * z / n
    centre = (p + z2n / 2.0) / (1.0 + z2n)
    half = z * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n)) / (1.0 + z2n)
    return max(0.0, centre - half), min(1.0, centre + half)
