"""Control allocation: from the virtual controls (U1..U4) of Eq. (3) to six rotor speeds.

Owns: the map from a Wrench to rotor speed commands in [0, W_max,i], using ONLY
the autopilot's nominal airframe and what the vehicle itself estimated (set_effectiveness,
set_lost from the fault manager; never the injected faults, DESIGN 4). Unknowns x_i = W_i^2, written as
  x1 = p13 + u2,  x3 = p13 - u2,  x4 = p24 + u3,  x2 = p24 - u3,
  x5 = C + q,     x6 = C - q,
so that Eq. (3) splits into U1 = 2 Kt (p13 + p24) + 2 K't C, U2 = 2 l Kt u2,
U3 = 2 l Kt u3 and U4 = 2 Kd (p24 - p13) + 2 K'd q.

The paper's design (Sec. 1): the coaxial pair spins at a constant nominal speed
carrying ``coax_share`` of the nominal weight and the peripheral rotors do roll,
pitch and the rest of the thrust. Thrust outside the peripherals' band
(p13 + p24)/2 in [p_min, p_max] W_max^2 goes to the pair's common part C, and
yaw to the pair's differential q (K'd = 40 Kd: the real yaw authority). So in a
healthy hover the pair sits at its nominal speed, and with Task 1's faults
(unknown here) the loop ends with the pair carrying most of the weight and
balancing yaw.

The peripherals' fourth degree of freedom, the split p13 - p24 between the
pairs (1, 3) and (2, 4), could give at most ~0.02 N m of yaw. It is used instead
to NULL THE ROTORS' NET ANGULAR MOMENTUM JH sum s_i W_i, with the spin signs s_i
of the nominal airframe (physically -YAW_SIGN_i; a nominal file may state Eq. (2)'s
signs to match the paper plant), the paper's stated purpose of the
counter-rotating pair (no gyroscopic torque).
Why (measured, tests/test_alloc_*.py and bench/task1_inprocess.py): after Task
1's faults the vehicle keeps only ~0.02 N m of right-roll and nose-down torque,
while the pair's speed difference for yaw balance (W5 ~ 1.4 W6) alone couples
roll and pitch rates by ~0.25 N m per rad/s; left in, that coupling exceeds the
remaining authority at 0.08 rad/s and every controller drifts away. A damaged
blade still spins, so the momentum the allocator nulls is the true one even
under faults. ``null_momentum``: "all" (default), "peripheral" (only the
peripherals' own imbalance) or "off" (equal split) for comparison.

Priority when something cannot be met (PX4's desaturation idea): roll/pitch
first (u2, u3 clipped only beyond what the peripherals can ever give; the
pairs' collectives rise to make room), then yaw (C is moved to make room for
q), then thrust. What could not be allocated is reported (``unallocated``) with
per-rotor ``saturated`` flags (x_i at 0 or at W_max,i^2). Peripheral rotors the fault
manager calls LOST (``set_lost``) are asked for no more in their own direction than the
momentum null allows (``_limit_lost``); the cut shows in ``unallocated``.

Closed form plus at most six safeguarded Newton steps for the momentum split,
plain floats (runs every control step). Assumes the four peripheral rotors share (Kt, Kd) and the
pair shares (K't, K'd) in the nominal model (checked). Frames FRD. Units SI.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from mqshared.airframe import Airframe
from autopilot.topics import Wrench

K_FLOOR = 0.05          # set_effectiveness: W^2 is scaled by at most 1 / K_FLOOR (20x)


@dataclass(frozen=True)
class AllocatorConfig:
    """Design choices of the allocation (documented defaults)."""

    # Share of the nominal weight on the pair at its nominal speed. 0.98 keeps the
    # peripherals near 0.28 W_max in hover: a fault on one of them then starts
    # with a small torque bias (0.95 l Kt x ~ 0.03 N m).
    coax_share: float = 0.98
    p_min: float = 0.05         # peripheral collective band, fraction of W_max^2
    p_max: float = 0.1          # (hover sits at 0.076: about +-0.15 N before the pair moves)
    null_momentum: str = "all"  # "all" rotors, "peripheral" only, or "off"
    lost_request_nm: float = 0.15   # _limit_lost: the floor of the cut of a lost rotor's direction


class Allocation(NamedTuple):
    """The result for one wrench (immutable). Motors 1..6 at index 0..5.

    ``achieved`` (what the nominal model says these speeds produce), ``unallocated``
    (requested - achieved) and ``saturated`` (x_i at 0 or at W_max,i^2) are derived
    when read, from the squared speeds as allocated: the control loop reads only
    ``normalized``, so the 250 Hz path does not build them. A NamedTuple, not a
    frozen dataclass, for the same reason: it is built at every control step.
    """

    w_cmd_rad_s: tuple[float, float, float, float, float, float]
    normalized: tuple[float, float, float, float, float, float]    # W_cmd / W_max in [0, 1]
    x_rad2_s2: tuple[float, float, float, float, float, float]     # W_cmd^2 before the sqrt
    requested: Wrench
    # (Kt, Kd, K't, K'd, l Kt, saturation thresholds, effectiveness k) of the allocator's model
    model: tuple

    @property
    def achieved(self) -> Wrench:
        k1, k2, k3, k4, k5, k6 = self.model[6]
        x1, x2, x3, x4, x5, x6 = self.x_rad2_s2
        x1, x2, x3, x4, x5, x6 = k1 * x1, k2 * x2, k3 * x3, k4 * x4, k5 * x5, k6 * x6
        kt, kd, ktc, kdc, lkt, _, _ = self.model
        return Wrench(kt * (x1 + x2 + x3 + x4) + ktc * (x5 + x6), lkt * (x1 - x3),
                      lkt * (x4 - x2), kd * (x2 + x4 - x1 - x3) + kdc * (x5 - x6))

    @property
    def unallocated(self) -> Wrench:
        a, r = self.achieved, self.requested
        return Wrench(r.thrust_n - a.thrust_n, r.roll_nm - a.roll_nm,
                      r.pitch_nm - a.pitch_nm, r.yaw_nm - a.yaw_nm)

    @property
    def saturated(self) -> tuple[bool, bool, bool, bool, bool, bool]:
        return tuple(x <= 0.0 or x >= t for x, t in zip(self.x_rad2_s2, self.model[5]))

    def __repr__(self) -> str:
        return (f"Allocation(w_cmd_rad_s={self.w_cmd_rad_s!r}, normalized={self.normalized!r}, "
                f"achieved={self.achieved!r}, unallocated={self.unallocated!r}, "
                f"saturated={self.saturated!r})")


def _pair_sign(spin) -> float:
    """-b/a for spin signs (a, -a, a, -a, b, -b); ValueError for any other pattern."""
    a, b = spin[0], spin[4]
    if tuple(spin) != (a, -a, a, -a, b, -b) or {a, b} - {1.0, -1.0}:
        raise ValueError(f"allocator: spin_sign {list(spin)} is not (a, -a, a, -a, b, -b) with a, b = +-1")
    return -b / a


class Allocator:
    """Six-rotor allocation for the nominal airframe (see the module docstring)."""

    def __init__(self, airframe: Airframe, config: AllocatorConfig | None = None):
        cfg = config or AllocatorConfig()
        if not 0.0 <= cfg.coax_share <= 1.0 or not 0.0 <= cfg.p_min <= cfg.p_max <= 1.0:
            raise ValueError("allocator: need 0 <= coax_share <= 1 and 0 <= p_min <= p_max <= 1")
        if not cfg.lost_request_nm > 0.0:
            raise ValueError(f"allocator: lost_request_nm must be > 0, got {cfg.lost_request_nm!r}")
        if cfg.null_momentum not in ("all", "peripheral", "off"):
            raise ValueError(f"allocator: null_momentum {cfg.null_momentum!r} is not all, peripheral or off")
        r = airframe.rotors
        kt, kd, wmax = r.thrust_coeff_n_s2, r.drag_torque_coeff_n_m_s2, r.speed_max_rad_s
        if len(set(kt[:4])) != 1 or len(set(kd[:4])) != 1 or kt[4] != kt[5] or kd[4] != kd[5]:
            raise ValueError("allocator: peripheral rotors must share Kt, Kd and the pair K't, K'd")
        self.config = cfg
        self._kt, self._kd, self._ktc, self._kdc = kt[0], kd[0], kt[4], kd[4]
        self._lkt = airframe.arm_length_m * kt[0]
        self._inv_2lkt = 0.5 / self._lkt
        self._wmax = tuple(float(w) for w in wmax)
        self._xmax = tuple(w * w for w in self._wmax)
        self._xsat = tuple(x * (1.0 - 1e-9) for x in self._xmax)
        self._inv_wmax = tuple(1.0 / w for w in self._wmax)
        self._xp = min(self._xmax[:4])
        self._half_xp = 0.5 * self._xp      # the largest |u2|, |u3|
        self._xc = min(self._xmax[4:])
        weight = airframe.mass_kg * airframe.gravity_m_s2
        self._c_nom = min(cfg.coax_share * weight / (2.0 * self._ktc), 0.5 * self._xc)
        self._p_lo = cfg.p_min * self._xp
        self._p_hi = cfg.p_max * self._xp
        self._pair_sign = _pair_sign(r.spin_sign)
        # Per-step constants, each computed exactly as allocate() used to inline it.
        ktc, kdc = self._ktc, self._kdc
        self._consts = (self._xp, self._xc, 0.5 * self._xp, 0.5 * self._xc, 2.0 * ktc * self._c_nom,
                        4.0 * self._kt, 2.0 * self._kt, 2.0 * ktc, 2.0 * kdc, 2.0 * self._kd,
                        self._inv_2lkt, self._p_lo, self._p_hi)
        self._null_all = cfg.null_momentum == "all"
        self._null_off = cfg.null_momentum == "off"
        self._lost_lim_u = cfg.lost_request_nm * self._inv_2lkt
        self.set_effectiveness((1.0,) * 6)
        self.set_lost()

    def set_effectiveness(self, k) -> None:
        """Rotor effectiveness k_i = 1 - beta_i (rotors 1..6) to allocate with, e.g. the autopilot's
        estimate (PX4's ControlAllocation::setEffectivenessMatrix). The distribution is computed in
        thrust space with the nominal coefficients (the closed form below) and each rotor's W^2 is
        then divided by its k_i (floored at K_FLOOR), so that it gives the thrust and reaction
        torque the closed form meant; a rotor that cannot is clamped at W_max and the shortfall
        shows in ``unallocated``. k_i = 0 switches rotor i off. All k_i = 1 (the default) is the
        nominal allocation bit for bit."""
        k = tuple(float(v) for v in k)
        if len(k) != 6 or not all(0.0 <= v <= 1.0 for v in k):
            raise ValueError(f"allocator: effectiveness needs 6 values in [0, 1], got {k!r}")
        self.effectiveness = k
        self._scaled = k != (1.0,) * 6
        # k = 0 is a rotor switched off (e.g. the partner of a lost one): commanded to 0.
        self._inv_k = tuple(0.0 if v == 0.0 else 1.0 / (v if v > K_FLOOR else K_FLOOR) for v in k)
        self._model = (self._kt, self._kd, self._ktc, self._kdc, self._lkt, self._xsat, k)

    @property
    def coax_nominal_speed_rad_s(self) -> float:
        return math.sqrt(self._c_nom)

    def set_lost(self, lost=(False,) * 4) -> None:
        """Peripheral rotors 1..4 judged LOST by the fault estimator (their effectiveness is not
        passed to set_effectiveness: dividing W^2 by ~0.05 breaks the momentum null). See
        _limit_lost for what the allocator does with them. All False (the default): the nominal
        allocation bit for bit."""
        self._lost = tuple(bool(v) for v in lost)
        if len(self._lost) != 4:
            raise ValueError(f"allocator: lost needs 4 flags (rotors 1..4), got {lost!r}")
        self._lost_any = any(self._lost)

    def allocate(self, wrench: Wrench) -> Allocation:
        u1, u4 = wrench.thrust_n, wrench.yaw_nm
        half, inv_2lkt = self._half_xp, self._inv_2lkt
        u2 = wrench.roll_nm * inv_2lkt
        u2 = -half if u2 < -half else half if u2 > half else u2
        u3 = wrench.pitch_nm * inv_2lkt
        u3 = -half if u3 < -half else half if u3 > half else u3
        if self._lost_any:
            u2, u3 = self._limit_lost(u1, u2, u3, u4)
        p13, p24, c, q = self._distribute(u1, u2, u3, u4)
        m1, m2, m3, m4, m5, m6 = self._xmax
        x1, x2, x3, x4, x5, x6 = p13 + u2, p24 - u3, p13 - u2, p24 + u3, c + q, c - q
        if self._scaled:
            i1, i2, i3, i4, i5, i6 = self._inv_k
            x1, x2, x3, x4, x5, x6 = x1 * i1, x2 * i2, x3 * i3, x4 * i4, x5 * i5, x6 * i6
        # Clamp into [0, W_max^2] (only reached when saturated).
        x1 = 0.0 if x1 < 0.0 else m1 if x1 > m1 else x1
        x2 = 0.0 if x2 < 0.0 else m2 if x2 > m2 else x2
        x3 = 0.0 if x3 < 0.0 else m3 if x3 > m3 else x3
        x4 = 0.0 if x4 < 0.0 else m4 if x4 > m4 else x4
        x5 = 0.0 if x5 < 0.0 else m5 if x5 > m5 else x5
        x6 = 0.0 if x6 < 0.0 else m6 if x6 > m6 else x6
        sq = math.sqrt
        w1, w2, w3, w4, w5, w6 = sq(x1), sq(x2), sq(x3), sq(x4), sq(x5), sq(x6)
        i1, i2, i3, i4, i5, i6 = self._inv_wmax
        return Allocation((w1, w2, w3, w4, w5, w6),
                          (w1 * i1, w2 * i2, w3 * i3, w4 * i4, w5 * i5, w6 * i6),
                          (x1, x2, x3, x4, x5, x6), wrench, self._model)

    def _limit_lost(self, u1: float, u2: float, u3: float, u4: float) -> tuple[float, float]:
        """(u2, u3) with a request that only a lost rotor gives cut back, on the pair whose split the
        momentum null pins (the one with the smaller collective: with rotors 1 and 2 lost after
        Task 1's faults, (2, 4) at 0.04-0.07 W_max^2 against (1, 3) at 0.16-0.27), to the largest
        value (not below ``lost_request_nm``) at which the split still nulls the rotors' momentum.
        Beyond it the request buys only the lost rotor's k of itself as torque, while the broken
        null's gyroscopic torque h_z omega (up to four times the weak torque) turns the vehicle the
        wrong way. Bisection in six steps; runs only while a lost rotor's direction is asked for."""
        l1, l2, l3, l4 = self._lost
        w2 = (l1 and u2 > 0.0) or (l3 and u2 < 0.0)
        w3 = (l4 and u3 > 0.0) or (l2 and u3 < 0.0)
        if not (w2 or w3):
            return u2, u3
        p13, p24, _, _ = self._distribute(u1, 0.0 if w2 else u2, 0.0 if w3 else u3, u4)
        pitch = p24 < p13
        if not (w3 if pitch else w2):
            return u2, u3
        u = u3 if pitch else u2
        sign, lo, hi = (1.0 if u > 0.0 else -1.0), self._lost_lim_u, abs(u)

        def cut(a: float) -> tuple[float, float]:
            return (u2, sign * a) if pitch else (sign * a, u3)

        if hi <= lo or self._null_ok(u1, *cut(hi), u4):
            return u2, u3
        for _ in range(6):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if self._null_ok(u1, *cut(mid), u4) else (lo, mid)
        return cut(lo)

    def _null_ok(self, u1: float, u2: float, u3: float, u4: float) -> bool:
        """Whether the distribution of (u1..u4) nulls the rotors' momentum (sum s_i W_i within
        2 % of sqrt(W_max^2) of a peripheral rotor)."""
        p13, p24, c, q = self._distribute(u1, u2, u3, u4)
        sq = math.sqrt
        c5, c6 = c + q, c - q
        if self._scaled:
            c5, c6 = c5 * self._inv_k[4], c6 * self._inv_k[5]
        m = self._pair_sign * (sq(max(c5, 0.0)) - sq(max(c6, 0.0)))
        g = (sq(max(p13 + u2, 0.0)) + sq(max(p13 - u2, 0.0))
             - sq(max(p24 - u3, 0.0)) - sq(max(p24 + u3, 0.0)))
        return abs(g - m) < 0.02 * sq(self._xp)

    def _distribute(self, u1: float, u2: float, u3: float, u4: float):
        """(p13, p24, c, q) for thrust u1, the half-differentials u2, u3 (already clipped) and yaw u4."""
        # Plain floats and conditional expressions instead of min()/max() calls (same
        # results, ties and NaN included): this runs every control step.
        xp, xc, half, half_c, thrust_nom, kt4, kt2, ktc2, kdc2, kd2, inv_2lkt, p_lo, p_hi = self._consts
        a2 = u2 if u2 > 0.0 else -u2
        a3 = u3 if u3 > 0.0 else -u3
        # Thrust: the peripherals' collective within its band; roll/pitch first, so
        # the pairs' collectives sum s (= p13 + p24) leaves room for u2 and u3.
        p = (u1 - thrust_nom) / kt4
        p = p_lo if p < p_lo else p_hi if p > p_hi else p
        s = 2.0 * p if 2.0 * p > a2 + a3 else a2 + a3
        # Yaw on the pair's differential; the pair's common part takes the rest of
        # the thrust, leaving room for q (yaw before thrust).
        q = u4 / kdc2
        q = -half_c if -half_c > q else q
        q = half_c if half_c < q else q
        aq = abs(q)
        top = xc - aq
        c = (u1 - kt2 * s) / ktc2
        c = aq if aq > c else c
        c = top if top < c else c
        # Null the rotors' net angular momentum with the split between the pairs;
        # the peripherals' collective rises if that needs it (the pair gives back).
        # With spin signs (a, -a, a, -a, b, -b), sum s_i W_i = 0 asks the peripherals for
        # (W1 + W3) - (W2 + W4) = -(b / a) (W5 - W6) = pair_sign (W5 - W6).
        if self._null_all:
            c5, c6 = c + q, c - q
            if self._scaled:            # the pair's speeds as they will be commanded
                c5, c6 = c5 * self._inv_k[4], c6 * self._inv_k[5]
            m = self._pair_sign * (math.sqrt(0.0 if 0.0 > c5 else c5) - math.sqrt(0.0 if 0.0 > c6 else c6))
        else:
            m = 0.0
        s_top = 2.0 * xp - a2 - a3
        # The smallest p13 + p24 for which that split is reachable: the short pair sits at
        # its floor (P = |u|, f = sqrt(2 |u|)); the other needs f(P, u) = F = |m| + that,
        # and f^2 = 2P + 2 sqrt(P^2 - u^2) gives P = (F^4 / 4 + u^2) / F^2. The smallest,
        # not a safer larger one: measured, every extra unit of peripheral collective is
        # extra torque bias when a peripheral rotor is damaged (Task 1 drifts ~60 m with
        # a 25 % margin).
        if m == 0.0:
            s_mom = abs(u2) + abs(u3)
        else:
            ub, ua = (u2, u3) if m > 0.0 else (u3, u2)
            f = abs(m) + math.sqrt(2.0 * abs(ua))
            f2 = f * f
            s_mom = (0.25 * f2 * f2 + ub * ub) / f2 + abs(ua)
        if s_mom > s:
            s = s_top if s_top < s_mom else s_mom
            c = (u1 - kt2 * s) / ktc2
            c = aq if aq > c else c
            c = top if top < c else c
        s = s_top if s_top < s else s
        if self._null_off:
            p13 = min(max(0.5 * s, a2, s - (xp - a3)), xp - a2, s - a3)
        else:
            p13 = self._momentum_split(s, u2, u3, m)
        p24 = s - p13
        # That split's own reaction torque 2 Kd (p24 - p13) is taken off the pair's yaw.
        room = xc - c
        room = room if room < c else c
        q = (u4 - kd2 * (p24 - p13)) / kdc2
        q = -room if -room > q else q
        q = room if room < q else q
        return p13, p24, c, q

    def _momentum_split(self, s: float, u2: float, u3: float, m: float) -> float:
        """p13 (with p24 = s - p13) such that sqrt(x1) + sqrt(x3) - sqrt(x2) - sqrt(x4) = m.

        g(p13) = f(p13, u2) - f(s - p13, u3), f(P, u) = sqrt(P + u) + sqrt(P - u), is
        increasing on the box that keeps every x_i in [0, Xmax]. Safeguarded Newton
        from the small-u closed form 2 sqrt(p13) - 2 sqrt(p24) = m, bisecting when a
        step leaves the bracket (f has infinite slope where a rotor reaches 0).
        The sqrt of the four x_i are guarded against -1e-10 rounding at the box
        edges; written out (no helper call) because this runs every control step.
        """
        xp = self._xp
        a2, a3 = abs(u2), abs(u3)
        lo = s - (xp - a3)
        lo = lo if lo > a2 else a2
        hi = s - a3
        top = xp - a2
        hi = hi if hi < top else top
        if hi <= lo:
            return 0.5 * (lo + hi)
        sq = math.sqrt
        x1, x3, x2, x4 = lo + u2, lo - u2, s - lo - u3, s - lo + u3
        if ((sq(x1) if x1 > 0.0 else 0.0) + (sq(x3) if x3 > 0.0 else 0.0)
                - (sq(x2) if x2 > 0.0 else 0.0) - (sq(x4) if x4 > 0.0 else 0.0)) >= m:
            return lo
        x1, x3, x2, x4 = hi + u2, hi - u2, s - hi - u3, s - hi + u3
        if ((sq(x1) if x1 > 0.0 else 0.0) + (sq(x3) if x3 > 0.0 else 0.0)
                - (sq(x2) if x2 > 0.0 else 0.0) - (sq(x4) if x4 > 0.0 else 0.0)) <= m:
            return hi
        h = 0.5 * m
        disc = 2.0 * s - h * h
        a = 0.5 * (h + sq(disc)) if disc > 0.0 else 0.0
        p13 = a * a
        if not lo < p13 < hi:
            p13 = 0.5 * (lo + hi)
        for _ in range(6):
            x1, x3, x2, x4 = p13 + u2, p13 - u2, s - p13 - u3, s - p13 + u3
            r1 = sq(x1) if x1 > 0.0 else 0.0
            r3 = sq(x3) if x3 > 0.0 else 0.0
            r2 = sq(x2) if x2 > 0.0 else 0.0
            r4 = sq(x4) if x4 > 0.0 else 0.0
            g = r1 + r3 - r2 - r4 - m
            if -1e-6 < g < 1e-6:
                break
            if g > 0.0:
                hi = p13
            else:
                lo = p13
            if r1 > 0.0 and r2 > 0.0 and r3 > 0.0 and r4 > 0.0:
                step = p13 - g / (0.5 * (1.0 / r1 + 1.0 / r3 + 1.0 / r2 + 1.0 / r4))
            else:
                step = lo
            p13 = step if lo <= step <= hi else 0.5 * (lo + hi)
        return p13
