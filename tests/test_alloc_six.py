"""Six-rotor allocation (autopilot/allocation): Eq. (3), the pair at nominal speed, priorities, momentum."""
import dataclasses
import math

import numpy as np
import pytest

from autopilot.allocation import Allocator, AllocatorConfig
from conftest import ROOT as REPO_ROOT
from autopilot.topics import Wrench
from mqshared.airframe import YAW_SIGN, load_airframe
from sim.physics import effectiveness_matrix

NOMINAL = load_airframe(REPO_ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
WEIGHT = NOMINAL.mass_kg * NOMINAL.gravity_m_s2
WMAX = np.array(NOMINAL.rotors.speed_max_rad_s)
B = np.array(effectiveness_matrix(NOMINAL))          # Eq. (3), independently from the plant's code


def wrench_of(w):
    return B @ (np.asarray(w) ** 2)


def momentum(w):
    """Net rotor spin sum s_i W_i with s_i = -YAW_SIGN_i (rad/s)."""
    return float(-np.dot(YAW_SIGN, w))


def test_healthy_hover_pair_at_nominal_speed():
    alloc = Allocator(NOMINAL)
    a = alloc.allocate(Wrench(WEIGHT, 0.0, 0.0, 0.0))
    w = np.array(a.w_cmd_rad_s)
    share = AllocatorConfig().coax_share
    assert w[4] == w[5] == pytest.approx(math.sqrt(share * WEIGHT / (2 * 8e-6)))
    assert w[4] == pytest.approx(alloc.coax_nominal_speed_rad_s)
    assert np.allclose(w[:4], w[0]) and 0.0 < w[0] < WMAX[0]
    # the pair carries coax_share of the weight, the peripherals the rest
    assert 2 * 8e-6 * w[4] ** 2 == pytest.approx(share * WEIGHT)
    assert np.allclose(wrench_of(w), [WEIGHT, 0, 0, 0], atol=1e-9)
    assert a.unallocated == Wrench(0.0, 0.0, 0.0, 0.0) or max(map(abs, (
        a.unallocated.thrust_n, a.unallocated.roll_nm, a.unallocated.pitch_nm, a.unallocated.yaw_nm))) < 1e-12
    assert np.allclose(a.normalized, w / WMAX) and not any(a.saturated)


def test_small_thrust_changes_stay_on_the_peripherals():
    alloc = Allocator(NOMINAL)
    w0 = alloc.allocate(Wrench(WEIGHT, 0.0, 0.0, 0.0)).w_cmd_rad_s
    w1 = alloc.allocate(Wrench(WEIGHT + 0.1, 0.02, -0.01, 0.0)).w_cmd_rad_s
    # (a tiny q trims the peripherals' own reaction torque: 1e-4 relative)
    assert w1[4] == pytest.approx(w0[4], rel=1e-4) and w1[5] == pytest.approx(w0[5], rel=1e-4)
    big = alloc.allocate(Wrench(1.5 * WEIGHT, 0.0, 0.0, 0.0)).w_cmd_rad_s
    assert big[4] > 1.2 * w0[4]                      # beyond the band the pair takes it


def test_feasible_wrenches_are_met_exactly_within_limits():
    alloc = Allocator(NOMINAL)
    rng = np.random.default_rng(11)
    residual = []
    for _ in range(300):
        u = np.array([rng.uniform(0.5, 1.6) * WEIGHT, *rng.uniform(-0.08, 0.08, 2), rng.uniform(-0.6, 0.6)])
        a = alloc.allocate(Wrench(*u))
        w = np.array(a.w_cmd_rad_s)
        assert np.all(w >= 0.0) and np.all(w <= WMAX)
        assert np.all((0.0 <= np.array(a.normalized)) & (np.array(a.normalized) <= 1.0))
        assert np.allclose(wrench_of(w), u, rtol=1e-9, atol=1e-9)
        ach = a.achieved
        assert np.allclose([ach.thrust_n, ach.roll_nm, ach.pitch_nm, ach.yaw_nm], wrench_of(w), atol=1e-9)
        residual.append(abs(momentum(w)))
    # The peripherals' split cancels the pair's spin momentum up to the yaw trim of
    # their own reaction torque (largest at low thrust with large yaw): a few rad/s
    # typically, against ~300 rad/s (median) with null_momentum="off".
    assert np.median(residual) < 6.0 and np.percentile(residual, 95) < 60.0


def test_momentum_nulling_is_what_removes_the_gyroscopic_coupling():
    u = Wrench(1.3 * WEIGHT, 0.03, -0.03, 0.5)            # yaw: W5 != W6, like Task 1's faults
    on = np.array(Allocator(NOMINAL).allocate(u).w_cmd_rad_s)
    off = np.array(Allocator(NOMINAL, AllocatorConfig(null_momentum="off")).allocate(u).w_cmd_rad_s)
    assert abs(momentum(off)) > 300.0 and abs(momentum(on)) < 10.0
    assert np.allclose(wrench_of(on), wrench_of(off), atol=1e-9)    # same wrench either way


def test_priority_roll_pitch_then_yaw_then_thrust():
    alloc = Allocator(NOMINAL)
    max_roll = NOMINAL.arm_length_m * 7e-7 * WMAX[0] ** 2
    # Roll beyond what rotors 1/3 can ever give: clipped there, the rest still met.
    a = alloc.allocate(Wrench(WEIGHT, 2.0 * max_roll, 0.0, 0.1))
    assert a.achieved.roll_nm == pytest.approx(max_roll)
    assert a.unallocated.roll_nm == pytest.approx(max_roll)
    assert a.achieved.thrust_n == pytest.approx(WEIGHT) and a.achieved.yaw_nm == pytest.approx(0.1)
    assert a.saturated[0] and a.saturated[2]
    # Yaw and thrust both beyond the pair: yaw kept (to 1 %: the peripherals' reaction
    # torque from the momentum split), thrust given up.
    a = alloc.allocate(Wrench(3.0 * WEIGHT, 0.0, 0.0, 1.5))
    assert abs(a.unallocated.yaw_nm) < 0.015
    assert a.unallocated.thrust_n > 0.1 * WEIGHT
    assert a.saturated[4]
    # Too little thrust for the roll/pitch demand: roll/pitch kept, extra thrust reported.
    a = alloc.allocate(Wrench(0.1, 0.05, -0.05, 0.0))
    assert a.unallocated.roll_nm == pytest.approx(0.0, abs=1e-12)
    assert a.unallocated.pitch_nm == pytest.approx(0.0, abs=1e-12)
    assert a.unallocated.thrust_n < 0.0


def test_zero_and_garbage_free():
    a = Allocator(NOMINAL).allocate(Wrench(0.0, 0.0, 0.0, 0.0))
    assert all(math.isfinite(v) and v >= 0.0 for v in a.w_cmd_rad_s)
    with pytest.raises(ValueError):
        Allocator(NOMINAL, AllocatorConfig(null_momentum="sometimes"))
    with pytest.raises(ValueError):
        Allocator(NOMINAL, AllocatorConfig(p_min=0.5, p_max=0.2))


def test_the_momentum_nulled_follows_the_nominal_spin_signs():
    """Physical signs null W1 - W2 + W3 - W4 - W5 + W6; Eq. (2)'s null W1 - W2 + W3 - W4 + W5 - W6."""
    from mqshared.airframe import SPIN_SIGN_EQ2, SPIN_SIGN_PHYSICAL
    eq2 = load_airframe(REPO_ROOT / "configs" / "autopilot" / "nominal_airframe_eq2.yaml")
    assert NOMINAL.rotors.spin_sign == SPIN_SIGN_PHYSICAL and eq2.rotors.spin_sign == SPIN_SIGN_EQ2
    assert dataclasses.replace(eq2, rotors=NOMINAL.rotors) == NOMINAL      # nothing else differs
    wrench = Wrench(NOMINAL.mass_kg * 9.81, 0.002, -0.003, 0.05)          # yaw: W5 != W6
    for af, signs in ((NOMINAL, SPIN_SIGN_PHYSICAL), (eq2, SPIN_SIGN_EQ2)):
        w = Allocator(af).allocate(wrench).w_cmd_rad_s
        # To within the pair's yaw correction made after the split (1 % of W5 - W6).
        assert abs(w[4] - w[5]) > 10.0
        assert abs(sum(s * wi for s, wi in zip(signs, w))) < 0.01 * abs(w[4] - w[5])


def test_a_spin_pattern_the_allocator_cannot_null_is_refused():
    bad = dataclasses.replace(NOMINAL, rotors=dataclasses.replace(NOMINAL.rotors, spin_sign=(1, 1, 1, -1, -1, 1)))
    with pytest.raises(ValueError, match="spin_sign"):
        Allocator(bad)
