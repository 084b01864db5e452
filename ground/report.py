"""Tracking errors and the IAE table of a flight (the paper's Table 3 criterion).

Owns: the error per axis and its integral of absolute value over a window.

- x, y, z: the sim's ground truth (HIL_STATE_QUATERNION, in NED around the
  vehicle's true start point, the paper's (0, 0, 0); ground/flightlog.py says
  why) minus the vehicle's streamed reference (POSITION_TARGET_LOCAL_NED), metres;
- phi, theta: the truth angles against zero (the paper's Eq. 27 has no roll or
  pitch reference), rad; psi: truth minus reference yaw, wrapped to [-pi, pi), rad.

Sampling: errors are taken at the truth samples. The reference is linearly
interpolated at those times (exact for the navigator's piecewise-linear
trajectory between its samples; the yaw reference is unwrapped first). The
window is clipped to where both truth and reference exist, and its ends are
interpolated, so it need not align with samples.

Integration: mqshared/metrics.py (the one IAE definition): the exact integral
of |e| for e linear between samples, i.e. the trapezoid rule on |e| with every
interval that changes sign split at its zero.
Units: m s for x, y, z and rad s for the angles. Resolution: the truth carries
lat/lon in degE7 (about 1.1 cm north, 0.9 cm east here) and alt in mm.

Estimate error (``estimate_error_iae``): the vehicle's position estimate
(LOCAL_POSITION_NED) minus the truth in the estimator's own frame, IAE per NED axis
(m s) with the same integral. North and east are about the vehicle's origin
(HOME_POSITION, the mean of its first GPS fixes), so the origin's own averaging error
is no estimate error; down is from where the vehicle started (every estimator takes its
height relative to its start: the baro, or the first truth sample). The estimate is
interpolated at the truth samples (it is streamed at the same 50 Hz, staggered).

Window defaults: t0 = mission start (ground/flightlog.py), duration = to the end.
Must not: print; reading the tlog is ground/tlog.py's job.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ground.flightlog import FlightLog, extract
from ground.tlog import read_tlog
from mqshared.metrics import iae_per_axis, integrate_abs, tilt_iae_lower_bound, wrap_angle
from mqshared.names import AXES, ESTIMATE_AXES, UNITS


def tracking_errors(log: FlightLog) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, errors) at the truth samples inside the reference's span; errors is N x 6 (AXES)."""
    if len(log.truth_t_s) == 0:
        raise ValueError("the log has no ground truth (HIL_STATE_QUATERNION from the sim)")
    if len(log.ref_t_s) == 0:
        raise ValueError("the log has no reference (POSITION_TARGET_LOCAL_NED)")
    inside = (log.truth_t_s >= log.ref_t_s[0]) & (log.truth_t_s <= log.ref_t_s[-1])
    t = log.truth_t_s[inside]
    err = np.empty((len(t), 6))
    for k in range(3):
        err[:, k] = log.truth_p_W_m[inside, k] - np.interp(t, log.ref_t_s, log.ref_p_W_m[:, k])
    err[:, 3:5] = log.truth_euler_rad[inside, 0:2]
    yaw_ref = np.interp(t, log.ref_t_s, np.unwrap(log.ref_yaw_rad))
    err[:, 5] = wrap_angle(log.truth_euler_rad[inside, 2] - yaw_ref)
    return t, err


def estimate_errors(log: FlightLog) -> tuple[np.ndarray, np.ndarray] | None:
    """(t_s, errors N x 3 in ESTIMATE_AXES, m) at the truth samples inside the estimate's span;
    None if the log has no estimate, no truth or no HOME_POSITION (the estimator's origin)."""
    if len(log.est_t_s) < 2 or len(log.truth_t_s) == 0 or log.start_in_home_m is None:
        return None
    inside = (log.truth_t_s >= log.est_t_s[0]) & (log.truth_t_s <= log.est_t_s[-1])
    t = log.truth_t_s[inside]
    # The truth is about the true start: shifted into the vehicle's frame horizontally.
    shift = (log.start_in_home_m[0], log.start_in_home_m[1], 0.0)
    err = np.empty((len(t), 3))
    for k in range(3):
        err[:, k] = np.interp(t, log.est_t_s, log.est_p_W_m[:, k]) - (log.truth_p_W_m[inside, k] + shift[k])
    return t, err


def estimate_error_iae(log: FlightLog, t0_s: float, t1_s: float) -> dict | None:
    """{north, east, down: IAE of the position estimate's error over [t0, t1], m s}, or None
    without an estimate (see estimate_errors)."""
    errors = estimate_errors(log)
    if errors is None:
        return None
    t, err = errors
    return {axis: integrate_abs(t, err[:, k], t0_s, t1_s)[0] for k, axis in enumerate(ESTIMATE_AXES)}


def iae_from_log(log: FlightLog, t0_s: float | None = None, duration_s: float | None = None) -> dict:
    """The IAE result of a FlightLog (see compute_iae for the keys)."""
    t, err = tracking_errors(log)
    if len(t) < 2:
        raise ValueError("fewer than two truth samples overlap the reference")
    if t0_s is None:
        if log.mission_start_s is None:
            raise ValueError("no armed AUTO.MISSION HEARTBEAT in the log: give the window start (t0)")
        t0_s = log.mission_start_s
    t_end = float(t[-1]) if duration_s is None else t0_s + duration_s
    start, stop = max(t0_s, float(t[0])), min(t_end, float(t[-1]))
    if stop <= start:
        raise ValueError(f"the window [{t0_s:g}, {t_end:g}] s holds no data (truth and reference "
                         f"overlap over [{t[0]:g}, {t[-1]:g}] s)")
    iae, peak = iae_per_axis(t, err, start, stop)
    inside = (t >= start) & (t <= stop)
    horizontal = np.sqrt(err[inside, 0] ** 2 + err[inside, 1] ** 2)
    return {
        "iae": iae,
        "max_abs_error": peak,
        "max_horizontal_error_m": float(horizontal.max()) if len(horizontal) else math.nan,
        "tilt_iae_bound": tilt_iae_lower_bound(log.ref_t_s, log.ref_p_W_m, log.ref_yaw_rad, start, stop),
        "estimate_error_iae": estimate_error_iae(log, start, stop),
        "t0_s": start,
        "duration_s": stop - start,
        "requested_t0_s": t0_s,
        "requested_duration_s": duration_s,
        "samples": int(np.count_nonzero(inside)),
        "mission_start_s": log.mission_start_s,
        "units": dict(UNITS),
        "notes": list(log.notes),
    }


def parse_window(text: str) -> tuple[float, float]:
    """``START:END`` (s after the mission start, 0 <= START < END); ValueError, one line, otherwise."""
    try:
        a, b = (float(x) for x in text.split(":"))
    except ValueError:
        raise ValueError(f"window {text!r}: expected START:END in seconds, e.g. 15:30") from None
    if not (math.isfinite(a) and math.isfinite(b) and 0.0 <= a < b):
        raise ValueError(f"window {text!r}: expected 0 <= START < END, finite")
    return a, b


def compute_iae(tlog_path: str | Path, t0_s: float | None = None, duration_s: float | None = None) -> dict:
    """IAE per axis of the flight in ``tlog_path`` over [t0, t0 + duration] (sim seconds).

    Returns {"iae": {x, y, z, phi, theta, psi}, "max_abs_error": {...}, "tilt_iae_bound",
    "estimate_error_iae": {north, east, down} or None, "t0_s",
    "duration_s" (the window actually used), "requested_t0_s", "requested_duration_s",
    "samples", "mission_start_s", "units", "notes"}. ValueError names what is missing.
    """
    return iae_from_log(extract(read_tlog(tlog_path)), t0_s, duration_s)


def markdown_table(result: dict, title: str | None = None) -> str:
    """The result as a markdown table, one row per axis."""
    lines = [] if title is None else [f"**{title}**", ""]
    lines += [
        f"IAE over t = {result['t0_s']:.3f} .. {result['t0_s'] + result['duration_s']:.3f} s "
        f"sim time ({result['duration_s']:.3f} s, {result['samples']} truth samples)",
        "",
        "| axis | IAE | unit | max abs error | unit |",
        "|---|---:|---|---:|---|",
    ]
    for axis in AXES:
        unit = result["units"][axis]
        lines.append(f"| {axis} | {result['iae'][axis]:.4f} | {unit} | "
                     f"{result['max_abs_error'][axis]:.4f} | {unit.split()[0]} |")
    bound = result["tilt_iae_bound"]
    lines += ["", f"kinematic lower bound of the IAE for this reference path (mqshared/metrics.py): "
                  f"phi >= {bound['phi']:.4f}, theta >= {bound['theta']:.4f} rad s"]
    if result["notes"]:
        lines += ["", *[f"note: {n}" for n in result["notes"]]]
    return "\n".join(lines)
