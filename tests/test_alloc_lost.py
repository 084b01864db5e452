"""The allocator's cut of a request only a LOST peripheral rotor gives (Allocator.set_lost, issue 10):
it holds the rotors' momentum null that a saturated weak side breaks, changes nothing else, and
the fault manager asks for it only while the recovered gains fly."""
import numpy as np
import pytest

from autopilot.allocation import Allocator, AllocatorConfig
from autopilot.fault_manager import FaultManager
from autopilot.topics import Wrench
from conftest import ROOT
from mqshared.airframe import load_airframe
from test_ftc_rate_bounds import H, L, _status

AF = load_airframe(ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
WEIGHT = AF.mass_kg * AF.gravity_m_s2
TASK1_K = (1.0, 1.0, 1.0, 1.0, 0.5, 1.0)        # rotor 5 degraded as after Task 1's faults (given to it)
LOST_1_2 = (True, True, False, False)           # rotors 1 and 2 lost (not given: k ~ 0.05)


def _momentum(a):
    """sum s_i W_i (rad/s) of the commanded speeds, with the nominal spin signs."""
    return sum(s * w for s, w in zip(AF.rotors.spin_sign, a.w_cmd_rad_s))


def _allocator(lost=None, k=TASK1_K):
    alloc = Allocator(AF)
    alloc.set_effectiveness(k)
    if lost is not None:
        alloc.set_lost(lost)
    return alloc


def test_no_lost_rotor_is_the_nominal_allocation_bit_for_bit():
    rng = np.random.default_rng(5)
    for k in ((1.0,) * 6, TASK1_K):
        plain, told = _allocator(k=k), _allocator((False,) * 4, k)
        for _ in range(500):
            w = Wrench(float(WEIGHT * rng.uniform(0.2, 2.0)), *(float(v) for v in rng.normal(size=3) * 0.3))
            assert told.allocate(w) == plain.allocate(w)


def test_both_weak_sides_saturated_keep_the_momentum_null():
    """Right roll (only rotor 1 gives it) and nose-down (only rotor 2) both asked for far beyond
    what is left: without the cut both weak sides saturate and the null breaks; with it the
    pinned pair's request is cut back just enough, never below lost_request_nm."""
    w = Wrench(WEIGHT, 0.4, -0.5, 0.0)
    w_max = AF.rotors.speed_max_rad_s[0]
    before, after = _allocator().allocate(w), _allocator(LOST_1_2).allocate(w)
    assert abs(_momentum(before)) > 0.25 * w_max
    assert abs(_momentum(after)) < 0.025 * w_max
    assert after.unallocated.pitch_nm < before.unallocated.pitch_nm - 0.1     # the nose-down cut
    assert after.achieved.pitch_nm <= -AllocatorConfig().lost_request_nm + 1e-9
    assert after.unallocated.roll_nm == pytest.approx(before.unallocated.roll_nm, abs=1e-12)


@pytest.mark.parametrize("roll_nm, pitch_nm", [(-0.4, 0.5), (-0.05, 0.05), (0.0, 0.0)])
def test_requests_of_the_strong_directions_are_not_cut(roll_nm, pitch_nm):
    w = Wrench(WEIGHT, roll_nm, pitch_nm, 0.01)
    assert _allocator(LOST_1_2).allocate(w) == _allocator().allocate(w)


def test_bad_lost_input_is_refused():
    with pytest.raises(ValueError, match="4 flags"):
        Allocator(AF).set_lost((True, False, False))
    with pytest.raises(ValueError, match="lost_request_nm"):
        Allocator(AF, AllocatorConfig(lost_request_nm=0.0))


def test_the_fault_manager_asks_for_the_cut_only_while_recovered():
    fm = FaultManager(AF, 0.004, active=True)
    assert fm.allocation_lost() == (False,) * 4                    # nothing decided yet
    fm.status = _status("recovered", (L, L, H, H, L, H))
    assert fm.allocation_lost() == LOST_1_2                         # peripheral rotors only
    for other in ("fault", "severe", "healthy"):
        fm.status = _status(other, (L, L, H, H, H, H))
        assert fm.allocation_lost() == (False,) * 4
