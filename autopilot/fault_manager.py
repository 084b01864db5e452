"""The fault manager: what the vehicle does about the rotor-effectiveness estimate.

Owns: a small state machine beside the commander, fed by the FDI layer
(autopilot/fdi/): every control period it steps the effectiveness estimator
with the raw IMU, turns its decisions into operator texts, and decides
- the gain set: ``healthy`` (fast gains) until a rotor is degraded or lost,
  then ``fault`` (the fault-tolerant bounds), switched in the same step as the
  decision (issue 10: the fast gains crash unless switched within ~30 ms);
  ``severe`` (tighter bounds, <controller>_severe.yaml) once a LOST peripheral rotor's
  k_hat is below ``severe_k``, latched until every rotor is healthy again: the
  fault-tolerant bounds brake with Task 1's 0.02 N m (beta 0.95), not with the
  0.012 N m of beta 0.97 (measured, configs/campaigns/task1_ftc_survival.yaml);
  ``recovered`` (<controller>_recovered.yaml: rate bound 0.12 rad/s, c3 10) once the same
  LOST peripheral rotors have held ``recover_hold_s`` with sigma below ``recover_sigma`` and k_hat
  below ``recover_k``
  (_recovered_rule; Task 1 on the EKF, seeds 1-30: median x IAE 8.26 -> 7.39, y 4.33 -> 4.43;
  bench/ftc_authority_bound.py: the weak torque alone would allow x 1.1, y 0.8 after 15 s), with
  direction-dependent rate bounds (rate_bounds -> AT2FBC.set_rate_bounds: the side only a lost
  rotor's weak torque brakes at their rate_max, the other at ``free_rate_rad_s``; seeds 1-30: median
  x 6.62, y 4.07);
- the allocation's effectiveness: k_hat of every DEGRADED rotor, 1 else. A LOST
  rotor is left at 1: dividing its W^2 by k < 0.25 commands it at W_max, and the
  allocator's momentum null (autopilot/allocation) then no longer holds - measured
  (bench/ftc_campaign.py, Task 1 on truth): passing k1 = k2 = 0.05 drifts 100+ m,
  leaving them at 1 flies x IAE 7.0; the controller's adaptation takes the rest;
- a feasibility verdict for yaw-holding hover with the ESTIMATED k (as
  ``mq-sim feasibility`` asks of the true beta; autopilot/fdi/feasibility.py);
  infeasible for ``infeasible_confirm_s`` at every estimator update (the estimate of a
  rotor just declared lost still swings: Task 1 on the EKF, seeds 24 and 25 of 30, was
  judged infeasible at the decision with k_hat 0.02 / 0.07 and landed or fell) -> the
  commander is asked to land (a controlled descent), with a CRITICAL text saying why, and a lost peripheral rotor's partner is switched
  off for the descent (see _transition);
- the relaxed hover (issue 11): SPIN, with ``spin_k`` the rotors the vehicle flies
  (autopilot/control/spin.py), when the vehicle can spin - each LOST peripheral rotor
  and its partner off leave exactly one peripheral pair and the coaxial pair
  (mqshared/relaxed_hover.py relaxed_pattern) - and either the confirmed verdict is
  infeasible (instead of LANDING) or a peripheral rotor has been LOST for ``spin_confirm_s``
  with k_hat below ``spin_k_max`` and no second decision that leaves no pair (_spin_rule says why).
States: NOMINAL -> SUSPECT (the estimator's innovation jumped beyond
``suspect_sigma``: the fault-tolerant gains at once, a window after the fault,
before any decision; back to NOMINAL after ``suspect_hold_s`` without one) ->
FAULT (a rotor degraded/lost, hover feasible) -> LANDING (infeasible throughout
infeasible_confirm_s; latched for the flight) or SPIN (the same, or the spin rule, with a
relaxed hover possible; latched for the flight). A rotor that recovers brings FAULT back
to NOMINAL (and the fast gains) only when every rotor is healthy again.
Every transition is a text (the vehicle sends it as STATUSTEXT; the tlog has it).

Manoeuvre guard (``gains_for``, active only): the fast gains fly the healthy vehicle
EXCEPT for ``guard_s`` after the reference velocity jumps (a mission corner: the
reference's velocity change beyond ``guard_accel_m_s2`` over one step). Why, measured
(bench/ftc_campaign.py task1_ekf, seed 2): Task 1's faults strike 40 ms into the 15 s
corner. The fast gains then accelerate the corner's rotation hard (roll/pitch torque
commands of 3-4 N m, ten times what the rotors give) and meant to brake it with the
rotors that are now lost; the 0.02 N m left brakes 0.5 rad/s at 0.6 rad/s^2, pitch
reaches 0.5 rad and the vehicle drifts away. Switched to the fault-tolerant gains 20 ms
BEFORE the fault it flies on (x IAE 7.6), 4 ms AFTER it (one control period, faster
than any detector) it drifts (131): no detector can save the fast gains there. The
guard keeps the corners' first 150 ms on the fault-tolerant gains (healthy Task 1 on
truth: x IAE 1.31 instead of 1.00) so that a fault may come at any time. It is a gain
schedule, not a fault state: no text.

``active`` False: monitor only (estimate, decisions, texts, health bit), no
gain switch, no effectiveness to the allocator, no landing.
Must not: import pymavlink, sockets, clocks or files, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from autopilot.commander_types import Severity
from autopilot.fdi.decision import DecisionConfig, RotorDecisions, RotorHealth
from autopilot.fdi.effectiveness import EffectivenessConfig, EffectivenessEstimate, EffectivenessEstimator
from autopilot.fdi.feasibility import hover_feasibility
from mqshared.airframe import N_ROTORS, Airframe
from mqshared.relaxed_hover import relaxed_pattern

HEALTHY_K = (1.0,) * N_ROTORS
_OPPOSITE = {0: 2, 2: 0, 1: 3, 3: 1}      # peripheral rotor index -> the one across (1-3, 2-4)


class FtcState(str, Enum):
    NOMINAL = "nominal"
    SUSPECT = "suspect"                 # an abrupt residual, no decision yet: fault-tolerant gains
    FAULT = "fault"
    LANDING = "landing"
    SPIN = "spin"                       # relaxed hover: yaw given up, the body spins (issue 11)


@dataclass(frozen=True, slots=True)
class FaultStatus:
    """What one step decided (immutable)."""

    estimate: EffectivenessEstimate
    health: tuple[RotorHealth, ...]
    state: FtcState
    gain_set: str                       # "healthy", "fault", "severe" or "recovered"
    effectiveness: tuple[float, ...]    # for the allocator (1 = nominal)
    texts: tuple[tuple[Severity, str], ...]
    land: bool                          # ask the commander to land now (once)
    spin_k: tuple[float, ...] | None = None   # SPIN: the rotors to fly with (0 = off), else None

    @property
    def motors_ok(self) -> bool:
        return all(h is RotorHealth.HEALTHY for h in self.health)


class FaultManager:
    def __init__(self, airframe: Airframe, period_s: float, active: bool = False,
                 estimator: EffectivenessConfig | None = None, decisions: DecisionConfig | None = None,
                 min_torque_nm: float = 0.01, suspect_sigma: float = 6.0, suspect_hold_s: float = 1.0,
                 guard_s: float = 0.15, guard_accel_m_s2: float = 5.0, severe_k: float = 0.04,
                 infeasible_confirm_s: float = 0.25, relaxed_hover: bool = True, spin_confirm_s: float = 0.3,
                 recover_hold_s: float = 2.0, recover_sigma: float = 0.05, recover_k: float = 0.075,
                 free_rate_rad_s: float = 0.17, spin_k_max: float = 0.075):
        self.airframe = airframe
        self.active = active
        self._relaxed_hover = relaxed_hover
        self._spin_confirm_us = round(spin_confirm_s * 1e6)
        self._estimator = EffectivenessEstimator(airframe, period_s, estimator)
        self._decisions = RotorDecisions(decisions)
        self._min_torque_nm = min_torque_nm
        self._suspect_sigma = suspect_sigma
        self._suspect_hold_us = round(suspect_hold_s * 1e6)
        self._guard_us = round(guard_s * 1e6)
        self._guard_accel = guard_accel_m_s2
        self._severe_k = severe_k
        self._confirm_us = round(infeasible_confirm_s * 1e6)
        self._recover_hold_us = round(recover_hold_s * 1e6)
        self._recover_sigma = recover_sigma
        self._recover_k = recover_k
        self._free_rate = free_rate_rad_s
        self._spin_k_max = spin_k_max
        self.reset()

    def reset(self) -> None:
        self._estimator.reset()
        self._decisions.reset()
        self.state = FtcState.NOMINAL
        self.status = None
        self._suspect_since = 0
        self._off = set()
        self._v_ref = None                  # (time_usec, reference velocity) of the last gains_for
        self._guard_until = -1
        self._severe = False
        self._infeasible_since = None       # time_usec the current infeasible verdict began
        self._spin_k = None
        self._lost_since = None             # (time_usec, the LOST peripheral rotors) of the spin rule
        self._recover = None                # (time_usec, the LOST peripheral rotors) of the recovered rule
        self._recovered = False

    def command(self, w_cmd_rad_s) -> None:
        """The rotor speed commands (rad/s) sent for the period starting now."""
        self._estimator.command(w_cmd_rad_s)

    def step(self, time_usec: int, gyro_B_rad_s, accel_B_m_s2, airborne: bool) -> FaultStatus:
        est = self._estimator.step(time_usec, gyro_B_rad_s, accel_B_m_s2, airborne)
        texts = []
        land = False
        changes = self._decisions.update(est) if est.updated else []
        for d in changes:
            if d.health is RotorHealth.LOST:
                texts.append((Severity.CRITICAL, f"Motor {d.motor} lost: effectiveness {d.k:.2f}"))
            elif d.health is RotorHealth.DEGRADED:
                texts.append((Severity.WARNING, f"Motor {d.motor} degraded: effectiveness {d.k:.2f}"))
            else:
                texts.append((Severity.NOTICE, f"Motor {d.motor} healthy again: effectiveness {d.k:.2f}"))
        health = tuple(self._decisions.health)
        latched = self.state in (FtcState.LANDING, FtcState.SPIN)
        if changes and not latched:
            self._transition(est, health, texts)
        if self._infeasible_since is not None and est.updated and not latched:
            land = self._confirm_infeasible(est, health, texts)
        self._suspicion(est, time_usec, texts)
        self._spin_rule(time_usec, est, health, texts)
        if self.state is FtcState.NOMINAL or not self.active:
            eff = HEALTHY_K
        else:
            eff = tuple(k if h is RotorHealth.DEGRADED else 1.0 for h, k in zip(health, est.k))
            if self.state is FtcState.LANDING:
                eff = tuple(0.0 if i in self._off else e for i, e in enumerate(eff))
        if self.state is FtcState.NOMINAL:
            self._severe = False
            self._recover, self._recovered = None, False
        elif any(h is RotorHealth.LOST and k < self._severe_k for h, k in zip(health[:4], est.k[:4])):
            self._severe = True
        gain_set = ("healthy" if not self.active or self.state is FtcState.NOMINAL
                    else "severe" if self._severe
                    else "recovered" if self._recovered_rule(time_usec, est, health, texts) else "fault")
        spin_k = self._spin_k if self.active else None
        self.status = FaultStatus(est, health, self.state, gain_set, eff, tuple(texts), land and self.active,
                                  spin_k)
        return self.status

    def gains_for(self, time_usec: int, v_ref_W_m_s) -> str:
        """The gain set to fly this control step, given the reference velocity (m/s) it tracks:
        ``fault`` / ``severe`` / ``recovered`` while the state machine says so, ``fault`` within ``guard_s`` of a reference velocity
        jump (the manoeuvre guard, module docstring), else ``healthy``. Monitor-only: ``healthy``."""
        v = (float(v_ref_W_m_s[0]), float(v_ref_W_m_s[1]), float(v_ref_W_m_s[2]))
        last, self._v_ref = self._v_ref, (time_usec, v)
        if not self.active:
            return "healthy"
        if last is not None and time_usec > last[0]:
            dx, dy, dz = v[0] - last[1][0], v[1] - last[1][1], v[2] - last[1][2]
            dv = math.sqrt(dx * dx + dy * dy + dz * dz)
            if dv > self._guard_accel * (time_usec - last[0]) * 1e-6:
                self._guard_until = time_usec + self._guard_us
        if self.status is not None and self.status.gain_set != "healthy":
            return self.status.gain_set
        return "fault" if time_usec < self._guard_until else "healthy"

    def rate_bounds(self, brake_rad_s: float):
        """The controller's implicit rate bounds (theta_lo, theta_hi, phi_lo, phi_hi), rad/s, while the
        recovered gains fly: ``brake_rad_s`` (their rate_max) on each side that only a lost rotor's weak
        torque can brake, ``free_rate_rad_s`` (at2fbc.yaml's 0.17) on the sides the strong torque
        brakes; None (symmetric) otherwise. Rotor 1 (left arm) gives right roll, so with it lost a
        LEFT roll rate is braked by it alone: phi_lo = -brake; rotor 3: phi_hi; rotor 2 (back arm)
        gives nose-down pitch, so with it lost a nose-up rate is braked by it alone: theta_hi;
        rotor 4: theta_lo. Why (bench/ftc_campaign.py task1 --windows): the strong side starts a
        rotation in 20 ms that the weak one takes ~0.3 s to stop."""
        lost = self._recovered_lost()
        if lost is None:
            return None
        free, brake = self._free_rate, brake_rad_s
        return (-brake if lost[3] else -free, brake if lost[1] else free,
                -brake if lost[0] else -free, brake if lost[2] else free)

    def allocation_lost(self) -> tuple[bool, bool, bool, bool]:
        """The peripheral rotors 1..4 the allocator is told are LOST (Allocator.set_lost: the request
        only they give is cut back where the momentum null needs it), while the recovered gains fly;
        all False otherwise. Not in the fault-tolerant phase: the transient after a fault needs every
        bit of the weak torque (Task 1, EKF seeds 1-10, with it there too: median x IAE 7.18 against
        4.67, no seed within the targets)."""
        return self._recovered_lost() or (False,) * 4

    def _recovered_lost(self):
        """Which of the peripheral rotors 1..4 are LOST while the recovered gains fly, else None."""
        st = self.status
        if st is None or st.gain_set != "recovered":
            return None
        return tuple(h is RotorHealth.LOST for h in st.health[:4])

    def _suspicion(self, est, time_usec: int, texts) -> None:
        if self.state is FtcState.NOMINAL and est.surprise > self._suspect_sigma:
            self.state, self._suspect_since = FtcState.SUSPECT, time_usec
            texts.append((Severity.WARNING, f"FTC: abrupt rotor-model residual ({est.surprise:.0f} sigma): "
                          + ("fault-tolerant gains" if self.active else "monitor only")))
        elif self.state is FtcState.SUSPECT and time_usec - self._suspect_since >= self._suspect_hold_us:
            self.state = FtcState.NOMINAL
            texts.append((Severity.NOTICE, "FTC: no rotor fault confirmed: nominal gains"
                          if self.active else "FTC: no rotor fault confirmed"))

    def _recovered_rule(self, time_usec: int, est, health, texts) -> bool:
        """FAULT with the same LOST peripheral rotors for ``recover_hold_s``, each k_hat's sigma
        below ``recover_sigma`` and each k_hat below ``recover_k``: the ``recovered`` gains
        (<controller>_recovered.yaml), made for the authority such a loss leaves (a lower rate bound
        that its ~0.02 N m at k 0.05 can brake; at k 0.1 the weak side brakes twice as hard and the
        fault-tolerant bounds fly better: beta 0.9 at 12.5-17.5 s, truth, x IAE 2.4-3.2 on them
        against 2.8-4.1 on the recovered ones).
        Why the hold and not the estimate alone (Task 1's estimate settles in 0.2-0.5 s): the
        vehicle's own transient after the fault needs the fault-tolerant bounds (measured, module
        docstring)."""
        if self.state is not FtcState.FAULT:
            self._recover, self._recovered = None, False
            return False
        lost = tuple(i for i, h in enumerate(health[:4]) if h is RotorHealth.LOST)
        if not lost:
            self._recover, self._recovered = None, False
            return False
        if self._recover is None or self._recover[1] != lost:
            self._recover, self._recovered = (time_usec, lost), False
        if not self._recovered and time_usec - self._recover[0] >= self._recover_hold_us \
                and all(est.sigma[i] < self._recover_sigma and est.k[i] < self._recover_k for i in lost):
            self._recovered = True
            texts.append((Severity.NOTICE, "FTC: rotor estimate settled: recovered gains"))
        return self._recovered

    def _spin_rule(self, time_usec: int, est, health, texts) -> None:
        """The relaxed hover for a LOST peripheral rotor (k_hat below k_lost, 25 %): once the same
        LOST set has held ``spin_confirm_s``, spin if it leaves exactly one pair (each lost rotor's
        partner off). The wait lets a second rotor's decision arrive (Task 1's rotors 1 and 2 are
        decided within ~0.1 s of each other: no pair is left, the yaw-holding fault gains fly on).
        Why not trust the yaw-holding verdict alone: a lost rotor's k_hat is ~0.05 (the estimator's
        accuracy), which "offers" 0.02 N m the verdict passes and no controller can use; and with
        rotors 1 and 3 lost together the roll signature cancels, so rotor 1 is seen only ~15 s later.
        Only while every LOST rotor's k_hat is below ``spin_k_max`` (0.075): a LOST rotor at k_hat 0.1 keeps
        0.04 N m, which the fault-tolerant gains fly, and Task 1's faults at beta 0.9 decide rotor 2 up
        to 0.42 s after rotor 1 (survival grid, 22.5 s: it spun on rotor 1 alone before this rule)."""
        if not (self._relaxed_hover and self.active) or self.state in (FtcState.LANDING, FtcState.SPIN):
            return
        lost = tuple(i for i, h in enumerate(health[:4]) if h is RotorHealth.LOST)
        if not lost:
            self._lost_since = None
            return
        if self._lost_since is None or self._lost_since[1] != lost:
            self._lost_since = (time_usec, lost)
            return
        if time_usec - self._lost_since[0] < self._spin_confirm_us:
            return
        if any(est.k[i] >= self._spin_k_max for i in lost):
            return          # not judged yet: k_hat 0.1 (beta 0.9) leaves 0.04 N m, a yaw-holding hover
        k = relaxed_pattern(self.airframe, [i for i, h in enumerate(health) if h is RotorHealth.LOST])
        self._lost_since = (time_usec + 10**12, lost)       # judged once per LOST set
        if k is not None:
            self._enter_spin(k, f"motor {', '.join(str(i + 1) for i in lost)} lost", texts)

    def _enter_spin(self, k, why: str, texts) -> None:
        self.state, self._spin_k = FtcState.SPIN, k
        off = ", ".join(str(i + 1) for i, v in enumerate(k) if v == 0.0)
        texts.append((Severity.CRITICAL, ("FTC: relaxed hover: " if self.active else "FTC: monitor only: ")
                      + f"{why}: spinning with rotors {off} off"))

    def _transition(self, est, health, texts) -> None:
        faulty = any(h is not RotorHealth.HEALTHY for h in health)
        if not faulty:
            self._infeasible_since = None
            if self.state in (FtcState.FAULT, FtcState.SUSPECT):
                self.state = FtcState.NOMINAL
                texts.append((Severity.NOTICE, "FTC: every rotor healthy: nominal gains"
                              if self.active else "FTC: every rotor healthy"))
            return
        if self.state in (FtcState.NOMINAL, FtcState.SUSPECT):
            self.state = FtcState.FAULT
            texts.append((Severity.WARNING, "FTC: rotor fault: fault-tolerant gains"
                          if self.active else "FTC: rotor fault (monitor only)"))
        if self._infeasible_since is None:
            self._infeasible_since = est.time_usec      # judged at this and every later update

    def _confirm_infeasible(self, est, health, texts) -> bool:
        """Hover feasibility with this update's estimate: feasible ends the question (until the
        next decision), infeasible throughout ``infeasible_confirm_s`` lands."""
        verdict = hover_feasibility(self.airframe, est.k, est.mass_factor, self._min_torque_nm)
        if verdict.feasible:
            self._infeasible_since = None
            return False
        if est.time_usec - self._infeasible_since >= self._confirm_us:
            self._infeasible_since = None
            k = relaxed_pattern(self.airframe, [i for i, h in enumerate(health) if h is RotorHealth.LOST])
            if k is not None and self._relaxed_hover:
                self._enter_spin(k, f"hover infeasible ({verdict.reason})", texts)
                return False
            self.state = FtcState.LANDING
            # A lost peripheral rotor leaves its axis' torque one way only: its partner across
            # the arm is switched off too, so that axis has no torque at all (rotors 1+3 lost
            # fly and land; measured, bench/ftc_campaign.py infeasible), for the descent.
            lost = [i for i, h in enumerate(health[:4]) if h is RotorHealth.LOST]
            self._off = set(lost) | {_OPPOSITE[i] for i in lost}
            texts.append((Severity.CRITICAL, ("FTC: landing: " if self.active else "FTC: monitor only: ")
                          + f"hover infeasible with the estimated effectiveness ({verdict.reason})"))
            return True
        return False
