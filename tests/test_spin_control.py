"""The relaxed-hover controller (issue 11) on the rigid plant and truth: rotors lost, the vehicle spins and holds position."""
import dataclasses

import numpy as np
import pytest

from autopilot.allocation.spin import SpinAllocator
from autopilot.control.spin import SpinController, SpinGains, interpolate_gains
from autopilot.topics import Reference, Wrench
from mqshared.airframe import load_airframe
from mqshared.strict_yaml import load_file
from sim.feasibility import lqr_gains
from sim.physics.rotors import effectiveness_matrix
from closed_loop import NOMINAL_AIRFRAME
from spin_loop import SPIN_GAINS, SensorEstimator, fly_spin

NOMINAL = load_airframe(NOMINAL_AIRFRAME)
GAINS = load_file(SPIN_GAINS, SpinGains)


def test_the_gain_table_is_the_lqr_design_of_its_weights():
    w = GAINS.weights
    for row in GAINS.table:
        for axis in ("roll", "pitch"):
            k = lqr_gains(NOMINAL, row.spin_rate_rad_s, axis, w.q_rate, w.q_axis, w.r_torque)
            assert getattr(row, axis) == pytest.approx(k, rel=1e-7, abs=1e-12)
    assert interpolate_gains(GAINS.table, 10.5, "pitch") == pytest.approx(
        [0.5 * (a + b) for a, b in zip(interpolate_gains(GAINS.table, 10.0, "pitch"),
                                       interpolate_gains(GAINS.table, 11.0, "pitch"))])
    assert interpolate_gains(GAINS.table, 99.0, "roll") == GAINS.table[-1].roll


@pytest.mark.parametrize("k,axis", [((0.0, 1.0, 0.0, 1.0, 1.0, 1.0), "pitch"), ((1.0, 0.0, 1.0, 0.0, 1.0, 1.0), "roll"),
                                    ((0.0, 1.0, 1.0, 0.8, 1.0, 0.9), "pitch")])
def test_allocation_gives_the_wrench_it_was_asked_for_within_its_limits(k, axis):
    alloc = SpinAllocator(NOMINAL, k, axis)
    losses = tuple(1.0 - v for v in k)
    for u in (Wrench(24.0, 0.0, 0.0, 0.012), Wrench(26.0, 0.15, -0.2, -0.05), Wrench(20.0, -0.3, 0.3, 0.1)):
        a = alloc.allocate(u)
        got = np.array(effectiveness_matrix(NOMINAL, losses)) @ np.array(a.x_rad2_s2)
        torque = u.roll_nm if axis == "roll" else u.pitch_nm
        want = [u.thrust_n, torque if axis == "roll" else 0.0, torque if axis == "pitch" else 0.0, u.yaw_nm]
        assert got == pytest.approx(want, abs=1e-9)
    big = alloc.allocate(Wrench(24.0, 5.0, 5.0, 0.0))
    assert max(abs(v) for v in (np.array(effectiveness_matrix(NOMINAL, losses)) @ np.array(big.x_rad2_s2))[1:3]) \
        == pytest.approx(alloc.torque_max_nm)
    with pytest.raises(ValueError, match="lost rotor"):
        SpinAllocator(NOMINAL, (0.0, 1.0, 1.0, 1.0, 1.0, 1.0), "roll")


def test_the_controller_refuses_a_pattern_without_exactly_one_usable_pair():
    with pytest.raises(ValueError, match="exactly one usable peripheral pair"):
        SpinController(NOMINAL, GAINS, (1.0,) * 6, 0.39)


@pytest.mark.parametrize("lost,spin", [((1, 3), 10.0), ((2, 4), -10.0), ((1,), 10.0)])
def test_rotors_lost_in_hover_the_vehicle_spins_and_holds_position(lost, spin):
    f = fly_spin(lost, t_loss_s=2.0, t_switch_s=2.3, t_end_s=14.0)
    assert not f.crashed, f.crash_reason
    late = f.window(7.0)                                  # from 5 s after the loss
    assert f.horizontal_error()[late].max() < 0.5
    assert np.abs(f.p[late, 2] - f.ref_p[late, 2]).max() < 0.3
    assert f.omega[late, 2] == pytest.approx(spin, abs=0.2)
    for m in lost:
        assert f.w[late, m - 1].max() < 1e-6           # commanded off (the lag decays to 0)


def test_a_step_while_spinning_is_flown_in_the_better_direction_within_3_s():
    def ref(t):
        return Reference(int(t * 1e6), (0.0, 0.0, -3.0) if t < 8.0 else (2.0, 1.0, -3.0),
                         (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)
    f = fly_spin((1, 3), t_end_s=14.0, reference=ref)
    assert not f.crashed
    assert f.horizontal_error()[f.window(11.5)].max() < 0.2
    assert f.tilt_deg.max() < GAINS.tilt_max_deg + 1.0


@pytest.mark.timeout(120)
def test_task4_on_the_ekf_and_the_estimate_at_15_rad_s():
    """Rotors 1+3 lost at 10 s (after the climb) on the sim's sensors and the EKF: the position holds;
    a second flight spins at 15 rad/s and the estimate keeps attitude and position."""
    f = fly_spin((1, 3), t_loss_s=10.0, t_switch_s=10.3, t_end_s=25.0, sensors=SensorEstimator("ekf", 1))
    assert not f.crashed, f.crash_reason
    late = f.window(15.0)
    assert f.horizontal_error()[late].max() < 0.5
    assert np.abs(f.p[late, 2] - f.ref_p[late, 2]).max() < 0.3
    fast = dataclasses.replace(GAINS, spin_rate_rad_s=15.0)
    f = fly_spin((1, 3), t_loss_s=10.0, t_switch_s=10.3, t_end_s=25.0, gains=fast, sensors=SensorEstimator("ekf", 2))
    late = f.window(15.0)
    assert not f.crashed and f.omega[late, 2] == pytest.approx(15.0, abs=0.3)
    assert f.att_err_deg[late].max() < 2.0 and f.pos_err_m[late].max() < 0.3
    assert f.horizontal_error()[late].max() < 0.5
