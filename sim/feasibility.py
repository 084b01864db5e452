"""Is hover feasible under given rotor faults, and with what margins? (DESIGN 3.3)

Owns: a small linear program over the squared rotor speeds x_i = W_i^2 in
[0, W_max,i^2] with the faulty effectiveness matrix B of Eq. (5), U = B x:
- equilibrium: some x gives U1 = m g and U2 = U3 = U4 = 0;
- controllability: holding U1 = m g and the other two torques at zero, each
  torque can be made strictly positive AND strictly negative (beyond TOL_NM),
  so a controller can push every axis both ways at hover;
- thrust margin: max U1 / (m g) with zero torques.
Hover is feasible iff both hold. With beta1 = beta3 = 1 the U2 row is zero and
hover is infeasible (no roll torque): the paper's Task 4 (DESIGN 3.3).
The variables are scaled to y_i = x_i / W_max,i^2 in [0, 1] for conditioning.

Units: N, N m, kg. Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from mqshared.airframe import Airframe
from mqshared.relaxed_hover import SpinTrim, spin_sign, spin_trim, tilt_model
from sim.physics.rotors import effectiveness_matrix

TOL_NM = 1e-6
AXES = ("roll", "pitch", "yaw")


@dataclass(frozen=True)
class Feasibility:
    losses: tuple[float, ...]
    mass_kg: float
    equilibrium: bool
    thrust_margin: float                          # max U1 / (m g) with zero torques; 0 if none
    torque_range_nm: tuple[tuple[float, float], ...]   # (min, max) per axis at hover
    controllable: tuple[bool, bool, bool]

    @property
    def feasible(self) -> bool:
        return self.equilibrium and all(self.controllable)

    @property
    def reason(self) -> str:
        if not self.equilibrium:
            return "no rotor speeds give U1 = m g with zero torques"
        missing = [f"no {axis} torque" if hi <= TOL_NM and lo >= -TOL_NM else
                   f"{axis} torque one way only" for axis, ok, (lo, hi) in
                   zip(AXES, self.controllable, self.torque_range_nm) if not ok]
        return ", ".join(missing)


def _clean(torque_nm: float) -> float:
    """Solver round-off below the tolerance reads as exactly zero."""
    return 0.0 if abs(torque_nm) < 0.1 * TOL_NM else torque_nm


def _lp(c, a_eq, b_eq):
    """Minimum of c.y subject to a_eq y = b_eq, 0 <= y <= 1; None if infeasible."""
    res = linprog(c, A_eq=a_eq, b_eq=b_eq, bounds=(0.0, 1.0), method="highs")
    return float(res.fun) if res.status == 0 else None


def assess(airframe: Airframe, losses, mass_scale: float = 1.0) -> Feasibility:
    """Hover feasibility of ``airframe`` with rotor losses beta_1..beta_6."""
    w_max_sq = np.square(airframe.rotors.speed_max_rad_s)
    B = np.array(effectiveness_matrix(airframe, losses)) * w_max_sq
    mass = airframe.mass_kg * mass_scale
    weight = mass * airframe.gravity_m_s2
    zero = np.zeros(6)
    equilibrium = _lp(zero, B, [weight, 0.0, 0.0, 0.0]) is not None
    max_thrust = _lp(-B[0], B[1:], [0.0, 0.0, 0.0])
    ranges, ok = [], []
    for j in (1, 2, 3):
        others = [k for k in (0, 1, 2, 3) if k != j]
        b_eq = [weight if k == 0 else 0.0 for k in others]
        lo = _lp(B[j], B[others], b_eq) if equilibrium else None
        hi = _lp(-B[j], B[others], b_eq) if equilibrium else None
        lo, hi = (0.0, 0.0) if lo is None or hi is None else (_clean(lo), _clean(-hi))
        ranges.append((lo, hi))
        ok.append(hi > TOL_NM and lo < -TOL_NM)
    return Feasibility(tuple(float(b) for b in losses), mass, equilibrium,
                       0.0 if max_thrust is None else -max_thrust / weight, tuple(ranges), tuple(ok))


def report_lines(f: Feasibility, label: str) -> list[str]:
    """A human-readable report of one assessment."""
    betas = " ".join(f"{i}:{b:g}" for i, b in enumerate(f.losses, start=1))
    lines = [f"{label}: beta {betas}, mass {f.mass_kg:g} kg",
             f"  equilibrium U1 = m g, U2 = U3 = U4 = 0: {'yes' if f.equilibrium else 'no'}",
             f"  thrust margin max U1 / (m g) = {f.thrust_margin:.3f}"]
    for axis, (lo, hi) in zip(AXES, f.torque_range_nm):
        lines.append(f"  {axis:<5} torque at hover: {lo:+.4f} .. {hi:+.4f} N m")
    lines.append("  hover: FEASIBLE" if f.feasible else f"  hover: INFEASIBLE ({f.reason})")
    return lines


# ---- relaxed hover: spinning about a vertical body z axis (mqshared/relaxed_hover.py) ----

SPIN_LIMIT_RAD_S = 20.0      # the spin rates the estimator is asked to handle (issue 11)


@dataclass(frozen=True)
class SpinPoint:
    trim: SpinTrim | None
    total_momentum_z: float      # Iz r + h_z (kg m^2/s): what a tilting torque must precess
    tilt_rank: int               # controllability rank of (p, q, d_x, d_y), 4 needed


@dataclass(frozen=True)
class RelaxedHover:
    losses: tuple[float, ...]
    spin_limit_rad_s: float
    spin_range_rad_s: tuple[float, float] | None   # r with U1 = m g, U2 = U3 = 0, U4 = k6 r; None: none
    points: tuple[SpinPoint, ...]
    best_sign: float                               # +1 / -1: the direction with the smaller |Iz r + h_z|

    @property
    def feasible(self) -> bool:
        return any(p.trim is not None and p.tilt_rank == 4 and p.trim.axes for p in self.points)


def tilt_rank(airframe: Airframe, spin_rate_rad_s: float, h_z: float, axis: str) -> int:
    """Rank of the controllability matrix of the 4-state tilt model (torque as the input)."""
    a5, _ = tilt_model(airframe, spin_rate_rad_s, h_z, axis)
    a = np.array([row[:4] for row in a5[:4]])
    b = np.array([row[4] for row in a5[:4]])
    cols = [b]
    for _ in range(3):
        cols.append(a @ cols[-1])
    return int(np.linalg.matrix_rank(np.column_stack(cols)))


def assess_relaxed(airframe: Airframe, losses, spin_limit_rad_s: float = SPIN_LIMIT_RAD_S,
                   n_points: int = 9) -> RelaxedHover:
    """Relaxed-hover answer for ``losses``: the spin rates with an equilibrium (LP over the
    squared speeds), and on ``n_points`` rates in [-limit, limit] the closed-form trim of
    mqshared/relaxed_hover.py, Iz r + h_z and the tilt subsystem's controllability rank."""
    k = tuple(1.0 - b for b in losses)
    w_max_sq = np.square(airframe.rotors.speed_max_rad_s)
    B = np.array(effectiveness_matrix(airframe, losses)) * w_max_sq
    weight = airframe.mass_kg * airframe.gravity_m_s2
    k6 = airframe.angular_drag_n_m_s_rad[2]
    lo = _lp(B[3], B[:3], [weight, 0.0, 0.0])
    hi = _lp(-B[3], B[:3], [weight, 0.0, 0.0])
    spin_range = None if lo is None or hi is None else (lo / k6, -hi / k6)
    iz = airframe.inertia_kg_m2[2]
    points = []
    for j in range(n_points):
        r = spin_limit_rad_s * (2.0 * j / (n_points - 1) - 1.0)
        trim = spin_trim(airframe, k, r)
        if trim is None:
            points.append(SpinPoint(None, 0.0, 0))
            continue
        rank = max((tilt_rank(airframe, r, trim.h_z_kg_m2_s, ax) for ax in trim.axes), default=0)
        if len(trim.axes) == 2:
            rank = 4                     # both torques: the tilt is fully actuated at any r
        points.append(SpinPoint(trim, iz * r + trim.h_z_kg_m2_s, rank))
    hover = spin_trim(airframe, k, 0.0)
    best = spin_sign(hover) if hover is not None else 1.0
    return RelaxedHover(tuple(float(b) for b in losses), spin_limit_rad_s, spin_range, tuple(points), best)


def relaxed_report_lines(f: RelaxedHover) -> list[str]:
    """A human-readable relaxed-hover report."""
    lines = [f"  relaxed hover (body spinning at r about a vertical body z axis, |r| <= {f.spin_limit_rad_s:g} rad/s):"]
    if f.spin_range_rad_s is None:
        lines.append("    no rotor speeds give U1 = m g with zero roll and pitch torque at any spin rate")
    else:
        a, b = f.spin_range_rad_s
        lines.append(f"    U1 = m g, U2 = U3 = 0 and U4 = k6 r hold for r in [{a:+.1f}, {b:+.1f}] rad/s")
    lines.append("     r rad/s   W1..W6 rad/s (trim)                  axes   Iz r + h_z  tilt rank")
    for p in f.points:
        if p.trim is None:
            continue
        t = p.trim
        w = " ".join(f"{x:6.0f}" for x in t.w_rad_s)
        lines.append(f"    {t.spin_rate_rad_s:+7.1f}   {w}  {','.join(t.axes) or '-':>11}  {p.total_momentum_z:+8.3f}"
                     f"   {p.tilt_rank}/4")
    if f.feasible:
        ok = [p.trim.spin_rate_rad_s for p in f.points if p.trim is not None and p.tilt_rank == 4]
        lines.append(f"  relaxed hover: FEASIBLE at r = {', '.join(f'{r:+g}' for r in ok)} rad/s; spin "
                     f"{'+' if f.best_sign > 0 else '-'}r (FRD): the smaller |Iz r + h_z| to precess")
    else:
        a, b = f.spin_range_rad_s or (0.0, 0.0)
        if f.spin_range_rad_s is not None and (a > f.spin_limit_rad_s or b < -f.spin_limit_rad_s):
            why = (f"holding yaw needs |r| >= {min(abs(a), abs(b)):.0f} rad/s, where the angular drag k6 r "
                   f"balances the rotors' yaw torque")
        else:
            why = "no torque axis usable both ways, or rank < 4"
        lines.append(f"  relaxed hover: INFEASIBLE ({why})")
    return lines


# Effectiveness patterns the LQR table is designed on: one usable pair per torque axis.
DESIGN_PATTERNS = {"roll": (1.0, 0.0, 1.0, 0.0, 1.0, 1.0), "pitch": (0.0, 1.0, 0.0, 1.0, 1.0, 1.0)}


def lqr_gains(airframe: Airframe, spin_rate_rad_s: float, axis: str, q_rate: float, q_axis: float,
              r_torque: float) -> tuple[float, ...]:
    """The continuous LQR gain K (u = -K x) of the tilt model at the relaxed-hover trim of
    ``spin_rate_rad_s`` with only the ``axis`` pair (the spin controller's table, designed
    offline: this uses scipy and runs in no flight)."""
    from scipy.linalg import solve_continuous_are

    trim = spin_trim(airframe, DESIGN_PATTERNS[axis], spin_rate_rad_s)
    a, b = tilt_model(airframe, spin_rate_rad_s, trim.h_z_kg_m2_s, axis)
    a, b = np.array(a), np.array(b).reshape(5, 1)
    q = np.diag([q_rate, q_rate, q_axis, q_axis, 0.0])
    p = solve_continuous_are(a, b, q, np.array([[r_torque]]))
    return tuple(float(v) for v in (b.T @ p).ravel() / r_torque)
