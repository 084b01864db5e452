"""The fault manager's relaxed-hover rule (issue 11), on decisions given directly (the FDI's own
estimator and decisions are tested in tests/test_fdi.py): a LOST peripheral rotor held 0.3 s with
exactly one pair left means SPIN; two LOST rotors that leave no pair (Task 1's 1 and 2) never do."""
import pytest

from autopilot.fault_manager import FaultManager, FtcState
from autopilot.fdi.decision import RotorHealth
from autopilot.fdi.effectiveness import EffectivenessEstimate
from autopilot.settings import load_nominal_airframe

AF = load_nominal_airframe()
H, L = RotorHealth.HEALTHY, RotorHealth.LOST
STEP_US = 4000


class Decisions:
    """Stands in for RotorDecisions: a health list the test sets; never a change to announce."""

    def __init__(self):
        self.health = [H] * 6

    def update(self, est):
        return []

    def reset(self):
        self.health = [H] * 6


class Estimator:
    """Stands in for the effectiveness estimator: k_hat per rotor as the test sets it."""

    def __init__(self):
        self.k = [1.0] * 6

    def step(self, time_usec, gyro, accel, airborne):
        return EffectivenessEstimate(time_usec, tuple(self.k), (0.01,) * 6, 1.0, True)

    def command(self, w):
        pass

    def reset(self):
        self.k = [1.0] * 6


def run(schedule, active=True, until_us=1_000_000, k_lost=0.02, k_at=None):
    """Step the manager; ``schedule``: {time_usec: {motor index: health}}; a LOST rotor's k_hat is
    ``k_lost`` (``k_at``: {time_usec: {motor index: k_hat}} changes it later)."""
    fm = FaultManager(AF, STEP_US * 1e-6, active=active)
    fm._decisions, fm._estimator = Decisions(), Estimator()
    texts = []
    for t in range(0, until_us, STEP_US):
        for i, h in schedule.get(t, {}).items():
            fm._decisions.health[i] = h
            fm._estimator.k[i] = k_lost if h is L else 1.0
        for i, k in (k_at or {}).get(t, {}).items():
            fm._estimator.k[i] = k
        status = fm.step(t, (0.0, 0.0, 0.0), (0.0, 0.0, -9.81), True)
        texts += [text for _, text in status.texts]
        if status.spin_k is not None:
            return t, status, texts
    return None, fm.status, texts


def test_a_lost_peripheral_rotor_held_0_3_s_means_spin_with_its_partner_off():
    t, status, texts = run({100_000: {0: L}})
    assert t == pytest.approx(100_000 + 300_000, abs=STEP_US)
    assert status.state is FtcState.SPIN and status.spin_k == (0.0, 1.0, 0.0, 1.0, 1.0, 1.0)
    assert texts == ["FTC: relaxed hover: motor 1 lost: spinning with rotors 1, 3 off"]


def test_two_lost_rotors_that_leave_no_pair_keep_the_yaw_holding_gains():
    t, status, texts = run({100_000: {0: L}, 180_000: {1: L}})        # Task 1's 1 and 2, 80 ms apart
    assert t is None and status.state is not FtcState.SPIN and status.spin_k is None and not texts


def test_monitor_only_never_spins():
    t, status, _ = run({100_000: {2: L}}, active=False)
    assert t is None and status.spin_k is None


def test_a_lost_rotor_that_keeps_some_effectiveness_is_flown_yaw_holding_until_it_is_gone():
    # k_hat 0.11 (beta 0.89): 0.04 N m is left, the fault-tolerant gains fly it; at 0.03 it spins
    t, status, texts = run({100_000: {0: L}}, k_lost=0.11)
    assert t is None and status.state is not FtcState.SPIN and not texts
    t, status, _ = run({100_000: {0: L}}, k_lost=0.11, k_at={600_000: {0: 0.03}})
    assert t == 600_000 and status.state is FtcState.SPIN
