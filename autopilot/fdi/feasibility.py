"""Is yaw-holding hover feasible with the ESTIMATED rotor effectiveness? (the autopilot's own check)

Owns: the question ``mq-sim feasibility`` answers (sim/feasibility.py, which the
autopilot may not import and which uses scipy), asked of the estimate: over the
scaled squared speeds y_i = W_i^2 / W_max,i^2 in [0, 1] and the nominal
effectiveness rows of Eq. (3) times k_i, U = B y,
- equilibrium: some y gives U1 = m g and U2 = U3 = U4 = 0;
- controllability: holding U1 = m g and the other two torques at zero, each
  torque reaches beyond +``min_torque_nm`` and below -``min_torque_nm``.
m is the nominal mass over the estimated mass factor. The margin is what makes
this a flight decision and not a mathematical one: with beta1 = beta2 = 0.95
(Task 1, flown) 0.020 N m of right roll is left; a rotor estimated at k = 0.02
still "offers" 0.008 N m, which no controller can use.

Method: exact linear programming by vertex enumeration (6 variables, at most 4
equalities: a basic solution has the rows' rank of variables free and the rest
at 0 or 1; at most 15 x 4 small systems per program), Gaussian elimination with
partial pivoting in plain floats: deterministic, no numpy, no scipy. A few
milliseconds per assessment: run on a decision change, not every step.

Must not: import pymavlink, sockets, clocks or files, or print.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations, product

from mqshared.airframe import N_ROTORS, ROTOR_XY_UNIT, YAW_SIGN, Airframe

AXES = ("roll", "pitch", "yaw")
_EPS = 1e-9


@dataclass(frozen=True)
class HoverFeasibility:
    k: tuple[float, ...]
    mass_kg: float
    equilibrium: bool
    torque_range_nm: tuple[tuple[float, float], ...]     # (min, max) per axis at hover; (0, 0) if none
    min_torque_nm: float

    @property
    def controllable(self) -> tuple[bool, ...]:
        m = self.min_torque_nm
        return tuple(hi > m and lo < -m for lo, hi in self.torque_range_nm)

    @property
    def feasible(self) -> bool:
        return self.equilibrium and all(self.controllable)

    @property
    def reason(self) -> str:
        if not self.equilibrium:
            return "no rotor speeds hold the weight with zero torques"
        m = self.min_torque_nm
        out = []
        for axis, (lo, hi) in zip(AXES, self.torque_range_nm):
            if hi <= m and lo >= -m:
                out.append(f"no {axis} torque")
            elif hi <= m or lo >= -m:
                out.append(f"{axis} torque one way only ({lo:+.3f} .. {hi:+.3f} N m)")
        return ", ".join(out)


def _reduce(rows, rhs):
    """Independent rows of [A | b] (echelon form); None if inconsistent."""
    a = [list(r) + [b] for r, b in zip(rows, rhs)]
    n = len(rows[0])
    out, col = [], 0
    scale = max((abs(v) for r in a for v in r[:n]), default=1.0) or 1.0
    while a and col < n:
        piv = max(range(len(a)), key=lambda i: abs(a[i][col]))
        if abs(a[piv][col]) <= _EPS * scale:
            col += 1
            continue
        p = a.pop(piv)
        for r in a:
            f = r[col] / p[col]
            for j in range(col, n + 1):
                r[j] -= f * p[j]
        out.append(p)
        col += 1
    b_scale = max((abs(b) for b in rhs), default=1.0) or 1.0
    if any(abs(r[n]) > 1e-9 * b_scale for r in a):     # leftover rows are 0 = b
        return None
    return [r[:n] for r in out], [r[n] for r in out]


def _solve(m, b):
    """Solve the square system m x = b (Gaussian elimination, partial pivoting); None if singular."""
    n = len(b)
    a = [list(m[i]) + [b[i]] for i in range(n)]
    for c in range(n):
        piv = max(range(c, n), key=lambda i: abs(a[i][c]))
        if abs(a[piv][c]) < 1e-12:
            return None
        a[c], a[piv] = a[piv], a[c]
        for i in range(c + 1, n):
            f = a[i][c] / a[c][c]
            for j in range(c, n + 1):
                a[i][j] -= f * a[c][j]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        x[i] = (a[i][n] - sum(a[i][j] * x[j] for j in range(i + 1, n))) / a[i][i]
    return x


def lp_min(c, rows, rhs):
    """min c.y subject to rows y = rhs, 0 <= y <= 1; None if infeasible."""
    n = len(c)
    reduced = _reduce(rows, rhs)
    if reduced is None:
        return None
    a, b = reduced
    m = len(a)
    best = None
    for basis in combinations(range(n), m):
        rest = [j for j in range(n) if j not in basis]
        sub = [[a[i][j] for j in basis] for i in range(m)]
        for bounds in product((0.0, 1.0), repeat=len(rest)):
            rhs_b = [b[i] - sum(a[i][j] * v for j, v in zip(rest, bounds)) for i in range(m)]
            yb = _solve(sub, rhs_b) if m else []
            if yb is None or any(v < -1e-9 or v > 1.0 + 1e-9 for v in yb):
                continue
            y = [0.0] * n
            for j, v in zip(basis, yb):
                y[j] = v
            for j, v in zip(rest, bounds):
                y[j] = v
            val = sum(ci * yi for ci, yi in zip(c, y))
            if best is None or val < best:
                best = val
    return best


def effectiveness_rows(airframe: Airframe, k) -> list[list[float]]:
    """U1..U4 per unit y_i = W_i^2 / W_max,i^2 with effectiveness k_i (nominal coefficients)."""
    r = airframe.rotors
    l_m = airframe.arm_length_m
    xmax = [w * w for w in r.speed_max_rad_s]
    t = [k[i] * r.thrust_coeff_n_s2[i] * xmax[i] for i in range(N_ROTORS)]
    return [t,
            [-ROTOR_XY_UNIT[i][1] * l_m * t[i] for i in range(N_ROTORS)],
            [ROTOR_XY_UNIT[i][0] * l_m * t[i] for i in range(N_ROTORS)],
            [YAW_SIGN[i] * k[i] * r.drag_torque_coeff_n_m_s2[i] * xmax[i] for i in range(N_ROTORS)]]


def hover_feasibility(airframe: Airframe, k, mass_factor: float = 1.0,
                      min_torque_nm: float = 0.01) -> HoverFeasibility:
    """Yaw-holding hover with effectiveness ``k`` (rotors 1..6) and the estimated mass factor."""
    rows = effectiveness_rows(airframe, k)
    mass = airframe.mass_kg / mass_factor
    weight = mass * airframe.gravity_m_s2
    zero = [0.0] * N_ROTORS
    equilibrium = lp_min(zero, rows, [weight, 0.0, 0.0, 0.0]) is not None
    ranges = []
    for j in (1, 2, 3):
        others = [i for i in range(4) if i != j]
        a = [rows[i] for i in others]
        b = [weight if i == 0 else 0.0 for i in others]
        lo = lp_min(rows[j], a, b) if equilibrium else None
        hi = lp_min([-v for v in rows[j]], a, b) if equilibrium else None
        ranges.append((0.0, 0.0) if lo is None or hi is None else (lo, -hi))
    return HoverFeasibility(tuple(float(x) for x in k), mass, equilibrium, tuple(ranges), min_torque_nm)
