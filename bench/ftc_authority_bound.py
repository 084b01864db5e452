"""Benchmark (not a test): the physics floor of Task 1's post-fault tracking error (issue 10).

After Task 1's faults (beta1 = beta2 = 0.95 at 15 s) rotor 1 (left arm) gives right roll and
rotor 2 (back arm) nose-down pitch with only k = 0.05 of l Kt W_max^2: those directions keep
0.0197 N m, the opposite ones 0.39 N m. Whatever the controller, the horizontal error
over 15-30 s cannot be lower than what the best torque history gives. This script finds that
history per axis by linear programming (scipy HiGHS): small-angle translation
x'' = -g theta, y'' = +g phi (NED), I theta'' = tau with tau in [-weak, strong] (pitch) and
[-strong, weak] (roll), the true airframe (configs/airframes/), the Task 1 reference of the
15-20 s and 20-25 s legs (4 -> 0 m north at 0.8 m/s, then 3 -> 0 m east at 0.6 m/s), starting
on the reference at 15 s; it minimises the IAE over 15-30 s, optionally with a tilt bound. It ignores the motor lag, the gyroscopic torque of the rotors' momentum and the
cross-coupling of the axes, so it is a LOWER bound: no controller can do better on this plant.

    python bench/ftc_authority_bound.py [--dt 0.02] [--k-lost 0.05]
Prints per axis, plan ("anticipating": one history for 15-30 s; "per corner": each corner from steady
flight on the reference, no anticipation) and tilt bound the minimum IAE 15-30 s and per window;
LAST line: ``ftc_bound_x_iae=<x> ftc_bound_y_iae=<y>`` (per corner, no tilt bound).
"""
from __future__ import annotations

import argparse
import sys

import numpy as np
from scipy.optimize import linprog
from scipy.sparse import lil_matrix

from mqshared.airframe import load_airframe
from sim.app import DEFAULT_AIRFRAME

T0_S, T1_S = 15.0, 30.0


def reference(axis: str, t: np.ndarray) -> np.ndarray:
    """Task 1's position reference (mission time, m) on the legs after the faults."""
    if axis == "x":     # 15-20 s: north 4 -> 0 at 0.8 m/s, then held
        return np.clip(4.0 - 0.8 * (t - 15.0), 0.0, 4.0)
    return np.clip(3.0 - 0.6 * (t - 20.0), 0.0, 3.0)     # 20-25 s: east 3 -> 0 at 0.6 m/s


def min_iae(axis: str, inertia: float, tau_lo: float, tau_hi: float, gain: float, dt: float,
            tilt_max: float | None, t0_s: float = T0_S, t1_s: float = T1_S):
    """Minimum of sum |p - ref| dt over [t0_s, t1_s] for p'' = gain * a, a'' = tau / I, tau in
    [tau_lo, tau_hi], starting ON the reference at the velocity of the leg before t0_s, level (exact zero-order-hold
    discretization). Returns (IAE, t, |e|), or None if the LP solver gives up."""
    n = int(round((t1_s - t0_s) / dt))
    t = t0_s + dt * np.arange(n + 1)
    ref = reference(axis, t)
    v0 = float(ref[0] - reference(axis, np.array([t0_s - 1e-3]))[0]) / 1e-3     # the leg before t0_s
    # variables per step k: p, v, a (angle), w (rate) for k = 0..n; tau, e for k = 0..n-1 / 0..n
    nv = 4 * (n + 1) + n + (n + 1)
    P, V, A, W = (lambda k: 4 * k), (lambda k: 4 * k + 1), (lambda k: 4 * k + 2), (lambda k: 4 * k + 3)
    U = lambda k: 4 * (n + 1) + k                           # noqa: E731
    E = lambda k: 4 * (n + 1) + n + k                       # noqa: E731
    b = 1.0 / inertia
    eq = lil_matrix((4 * n + 4, nv))
    beq = np.zeros(4 * n + 4)
    r = 0
    for k in range(n):          # exact ZOH of the quadruple integrator with tau piecewise constant
        rows = (
            (P, {P(k): 1, V(k): dt, A(k): gain * dt ** 2 / 2, W(k): gain * dt ** 3 / 6, U(k): gain * b * dt ** 4 / 24}),
            (V, {V(k): 1, A(k): gain * dt, W(k): gain * dt ** 2 / 2, U(k): gain * b * dt ** 3 / 6}),
            (A, {A(k): 1, W(k): dt, U(k): b * dt ** 2 / 2}),
            (W, {W(k): 1, U(k): b * dt}),
        )
        for nxt, terms in rows:
            eq[r, nxt(k + 1)] = -1.0
            for j, c in terms.items():
                eq[r, j] += c
            r += 1
    for j, val in ((P(0), ref[0]), (V(0), v0), (A(0), 0.0), (W(0), 0.0)):
        eq[r, j] = 1.0
        beq[r] = val
        r += 1
    ub = lil_matrix((2 * (n + 1), nv))       # e_k >= +-(p_k - ref_k)
    bub = np.zeros(2 * (n + 1))
    for k in range(n + 1):
        ub[2 * k, P(k)], ub[2 * k, E(k)], bub[2 * k] = 1.0, -1.0, ref[k]
        ub[2 * k + 1, P(k)], ub[2 * k + 1, E(k)], bub[2 * k + 1] = -1.0, -1.0, -ref[k]
    bounds = [(None, None)] * nv
    for k in range(n + 1):
        if tilt_max is not None:
            bounds[A(k)] = (-tilt_max, tilt_max)
        bounds[E(k)] = (0.0, None)
    for k in range(n):
        bounds[U(k)] = (tau_lo, tau_hi)
    cost = np.zeros(nv)
    for k in range(n + 1):      # trapezoid weights
        cost[E(k)] = dt * (0.5 if k in (0, n) else 1.0)
    res = linprog(cost, A_ub=ub.tocsr(), b_ub=bub, A_eq=eq.tocsr(), b_eq=beq, bounds=bounds, method="highs")
    if res.status != 0:
        return None
    e = res.x[[E(k) for k in range(n + 1)]]
    return float(res.fun), t, e


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=0.02, help="time step of the torque history (s)")
    ap.add_argument("--k-lost", type=float, default=0.05, help="effectiveness of rotors 1 and 2 (1 - beta)")
    args = ap.parse_args(argv)
    af = load_airframe(DEFAULT_AIRFRAME)
    r = af.rotors
    lkt_x = [af.arm_length_m * kt * w * w for kt, w in zip(r.thrust_coeff_n_s2, r.speed_max_rad_s)]
    ix, iy, _ = af.inertia_kg_m2
    g = af.gravity_m_s2
    # pitch U3 = l Kt (W4^2 - W2^2): nose-down (negative) from rotor 2 only; roll U2 = l Kt (W1^2 - W3^2)
    axes = {"x": (iy, -args.k_lost * lkt_x[1], lkt_x[3], -g), "y": (ix, -lkt_x[2], args.k_lost * lkt_x[0], g)}
    print(f"weak torque: nose-down {args.k_lost * lkt_x[1]:.4f} N m (Iy {iy}), right roll "
          f"{args.k_lost * lkt_x[0]:.4f} N m (Ix {ix}); strong {lkt_x[3]:.3f} / {lkt_x[2]:.3f} N m")
    best = {}
    # "anticipating": one torque history for 15-30 s (it may tilt before a corner: the mission is known);
    # "per corner": each corner (15, 20, 25 s) flown from steady flight on the reference, no anticipation.
    plans = {"anticipating": ((15.0, 30.0),), "per corner": ((15.0, 20.0), (20.0, 25.0), (25.0, 30.0))}
    for tilt in (None, 0.3):
        for plan, segments in plans.items():
            for axis, (inertia, lo, hi, gain) in axes.items():
                parts = [min_iae(axis, inertia, lo, hi, gain, args.dt, tilt, a, b) for a, b in segments]
                if any(p is None for p in parts):
                    print(f"axis {axis} {plan}: the LP solver gave up")
                    continue
                t = np.concatenate([p[1] for p in parts])
                e = np.concatenate([p[2] for p in parts])
                win = [sum(float(np.trapezoid(p[2][(p[1] >= a) & (p[1] <= b)], p[1][(p[1] >= a) & (p[1] <= b)]))
                           for p in parts) for a, b in ((15, 20), (20, 25), (25, 30))]
                iae = sum(p[0] for p in parts)
                print(f"axis {axis} {plan:12s} tilt bound {'none' if tilt is None else f'{tilt:.2f} rad':8s} "
                      f"min IAE 15-30 s {iae:6.3f}   15-20 / 20-25 / 25-30 s: " + " / ".join(f"{w:.3f}" for w in win))
                best.setdefault(plan, {})[axis] = iae if tilt is None else best.get(plan, {}).get(axis)
    c = best["per corner"]
    print(f"ftc_bound_x_iae={c['x']:.3f} ftc_bound_y_iae={c['y']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
