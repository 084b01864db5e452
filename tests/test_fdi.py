"""The FDI layer (autopilot/fdi): rotor-effectiveness estimator, decisions, hover feasibility,
and the effectiveness-driven allocator, flown in process against the plant (tests/closed_loop.py)."""

import numpy as np
import pytest

import closed_loop as cl
from autopilot.allocation import Allocator
from autopilot.fdi.decision import RotorDecisions, RotorHealth, prob_below
from autopilot.fdi.effectiveness import EffectivenessEstimate, EffectivenessEstimator
from autopilot.fdi.feasibility import hover_feasibility
from autopilot.topics import Wrench
from mqshared.airframe import load_airframe

NOMINAL = load_airframe(cl.NOMINAL_AIRFRAME)


class Observer:
    """The estimator + decisions on the in-process loop: IMU = truth (+ seeded white noise)."""

    def __init__(self, noise: bool = False, seed: int = 1):
        self.est = EffectivenessEstimator(NOMINAL, 0.004)
        self.dec = RotorDecisions()
        self.rng = np.random.default_rng(seed) if noise else None
        self.k, self.decisions = [], []

    def __call__(self, t, tr, allocation):
        gyro, acc = tr.omega_B_rad_s, tr.specific_force_B_m_s2
        if self.rng is not None:
            n = self.rng.standard_normal(6).tolist()
            gyro = tuple(g + 0.003 * x for g, x in zip(gyro, n[:3]))
            acc = tuple(a + 0.05 * x for a, x in zip(acc, n[3:]))
        e = self.est.step(round(t * 1e6), gyro, acc, -tr.p_W_m[2] > 0.5)
        if e.updated:
            self.decisions += [(t, d.motor, d.health) for d in self.dec.update(e)]
        self.est.command(allocation.w_cmd_rad_s)
        self.k.append((t, *e.k, e.mass_factor))

    def at(self, t_s):
        return next(row for row in self.k if row[0] >= t_s - 1e-9)


def _fly(faults=(), plant_changes=(), noise=False, t_end=20.0):
    obs = Observer(noise)
    flight = cl.fly("at2fbc", t_end_s=t_end, faults=faults, plant_changes=plant_changes, on_step=obs)
    assert not flight.crashed
    return obs


@pytest.mark.parametrize("noise", [False, True])
def test_healthy_rectangle_raises_no_alarm(noise):
    obs = _fly(noise=noise, t_end=25.0)
    assert obs.decisions == []
    ks = np.array([row[1:7] for row in obs.k if row[0] > 6.0])
    assert ks.min() > 0.9


def test_task1_faults_are_found_sized_and_told_apart():
    obs = _fly(faults=cl.TASK1_FAULTS)
    first = {}
    for t, motor, health in obs.decisions:
        first.setdefault(motor, (t, health))
    assert set(first) == {1, 2, 5}                       # no other rotor is blamed
    lost = {m: t for t, m, h in obs.decisions if h is RotorHealth.LOST}
    assert set(lost) == {1, 2} and all(t - 15.0 < 0.2 for t in lost.values())   # lost within 0.2 s
    assert first[5][1] is RotorHealth.DEGRADED and first[5][0] - 15.0 < 0.2
    k = obs.at(17.0)                                     # within 0.05 two seconds on
    assert k[1] == pytest.approx(0.05, abs=0.05) and k[2] == pytest.approx(0.05, abs=0.05)
    assert k[5] == pytest.approx(0.5, abs=0.05)
    assert min(k[3], k[4], k[6]) > 0.9


@pytest.mark.parametrize("motor, beta", [(3, 0.5), (6, 0.3), (6, 0.2), (5, 0.2)])
def test_single_partial_loss_converges(motor, beta):
    obs = _fly(faults=((15.0, motor, beta),), t_end=18.0)
    k = obs.at(17.0)
    assert k[motor] == pytest.approx(1.0 - beta, abs=0.05)
    assert [m for _, m, _ in obs.decisions] == [motor]


@pytest.mark.parametrize("motor", [1, 2, 3, 4])
def test_small_peripheral_loss_on_a_noisy_imu_is_sized_within_2_s(motor):
    """beta 0.3, the smallest of the issue's peripheral range: what the c k_i gauge and a
    pair's unexcited sum mode used to bias (seed 2: beta_hat 0.23-0.25)."""
    obs = Observer(noise=True, seed=2)
    flight = cl.fly("at2fbc", t_end_s=17.0, faults=((15.0, motor, 0.3),), on_step=obs)
    assert not flight.crashed
    assert obs.at(17.0)[motor] == pytest.approx(0.7, abs=0.05)
    assert {m for _, m, _ in obs.decisions} <= {motor}


def test_the_gauge_puts_the_strongest_rotor_at_one():
    """Every row sees only c k_i: the estimator pins the freedom, so healthy k stay near 1
    and a common drift goes to the mass factor."""
    obs = _fly(noise=True, t_end=12.0)
    est = obs.est
    states = (*est._f13.x, *est._f24.x, *est._fc.x[:2])     # before the report's clip at 1
    assert max(states) == pytest.approx(1.0, abs=1e-12) and min(states) > 0.93
    assert est.estimate.mass_factor == pytest.approx(1.0, abs=0.02)     # nominal mass flown


def test_a_thrust_shortfall_is_told_from_a_mass_change_by_the_yaw_torque_it_brings():
    est = EffectivenessEstimator(NOMINAL, 0.004)
    d_thrust = -2.4                                   # N: beta 0.2 on a coaxial rotor at hover
    yaw6 = d_thrust * est._yaw[5] / est._kt[5]         # N m: the reaction torque rotor 6's loss brings
    assert est._coaxial_signature(d_thrust, yaw6) and est._coaxial_signature(d_thrust, -yaw6)
    assert est._coaxial_signature(d_thrust, 0.6 * yaw6)
    assert not est._coaxial_signature(d_thrust, 0.0) and not est._coaxial_signature(d_thrust, 0.4 * yaw6)


def test_task3_mass_change_is_no_rotor_fault():
    obs = _fly(plant_changes=((10.0, 1.2, 1.2), (20.0, 1.0, 1.0)), t_end=22.0)
    assert obs.decisions == []
    assert obs.at(15.0)[7] == pytest.approx(1.0 / 1.2, abs=0.04)     # the mass factor took it
    assert min(obs.at(15.0)[1:7]) > 0.9


def _estimate(t_us, k, sigma=0.03):
    return EffectivenessEstimate(t_us, tuple(k), (sigma,) * 6, 1.0, True)


def test_decisions_need_confirmation_and_release_with_hysteresis():
    d = RotorDecisions()
    healthy = (1.0,) * 6
    lost = (0.05,) + (1.0,) * 5
    assert d.update(_estimate(0, lost)) == []                    # seen once: not yet
    out = d.update(_estimate(12_000, lost))
    assert [(x.motor, x.health) for x in out] == [(1, RotorHealth.LOST)]
    assert d.update(_estimate(24_000, (0.3,) + (1.0,) * 5)) == []   # P(k < 0.25) ~ 0.05 < 0.5, but held
    t = 24_000
    while t < 1_100_000:
        t += 12_000
        out = d.update(_estimate(t, healthy))
        if out:
            break
    assert [(x.motor, x.health) for x in out] == [(1, RotorHealth.HEALTHY)]
    assert t >= 1_000_000                                        # released only after release_s
    assert prob_below(0.25, 0.25, 0.1) == pytest.approx(0.5)


def test_feasibility_agrees_with_the_sims_linear_program():
    from sim.feasibility import assess
    rng = np.random.default_rng(0)
    for n in range(60):
        beta = np.where(rng.random(6) < 0.5, 0.0, np.where(rng.random(6) < 0.5, 1.0, rng.random(6)))
        beta = tuple(float(b) for b in beta)
        ref = assess(NOMINAL, beta)
        mine = hover_feasibility(NOMINAL, tuple(1.0 - b for b in beta), min_torque_nm=1e-6)
        assert mine.feasible == ref.feasible and mine.equilibrium == ref.equilibrium, beta
        assert np.allclose(mine.torque_range_nm, ref.torque_range_nm, atol=1e-6), beta


@pytest.mark.parametrize("k, feasible, why", [
    ((0.05, 0.05, 1, 1, 0.5, 1), True, ""),                   # Task 1: 0.020 N m left is usable
    ((0.0, 1, 1, 1, 1, 1), False, "roll torque one way only"),
    ((0.0, 1, 0.0, 1, 1, 1), False, "no roll torque"),
    ((1, 1, 1, 1, 1, 0.0), False, "no rotor speeds"),
    ((0.02, 1, 1, 1, 1, 1), False, "roll torque one way only"),   # 0.008 N m: below the margin
])
def test_feasibility_verdicts(k, feasible, why):
    v = hover_feasibility(NOMINAL, k)
    assert v.feasible is feasible and why in v.reason


def test_healthy_effectiveness_is_todays_allocation_bit_for_bit():
    rng = np.random.default_rng(4)
    plain, driven = Allocator(NOMINAL), Allocator(NOMINAL)
    driven.set_effectiveness((0.3, 1.0, 0.5, 1.0, 0.5, 0.9))
    driven.set_effectiveness((1.0,) * 6)
    for _ in range(300):
        w = Wrench(float(rng.uniform(5, 60)), *(float(x) for x in rng.normal(0, 0.2, 3)))
        assert driven.allocate(w) == plain.allocate(w)


def test_effectiveness_allocation_delivers_the_wrench_with_a_weak_coaxial_rotor():
    alloc = Allocator(NOMINAL)
    k = (1.0, 1.0, 1.0, 1.0, 0.5, 1.0)
    alloc.set_effectiveness(k)
    w = Wrench(24.0, 0.01, -0.02, 0.05)
    a = alloc.allocate(w)
    got = a.achieved                       # with the effectiveness it was given
    assert (got.thrust_n, got.roll_nm, got.pitch_nm, got.yaw_nm) == pytest.approx((24.0, 0.01, -0.02, 0.05), abs=1e-6)
    assert a.x_rad2_s2[4] > 1.9 * Allocator(NOMINAL).allocate(w).x_rad2_s2[4]    # rotor 5 works twice as hard
    with pytest.raises(ValueError):
        alloc.set_effectiveness((1.0,) * 5)
    with pytest.raises(ValueError):
        alloc.set_effectiveness((1.2,) + (1.0,) * 5)


def test_manoeuvre_guard_flies_the_fault_tolerant_gains_just_after_a_reference_velocity_jump():
    from autopilot.fault_manager import FaultManager
    fm = FaultManager(NOMINAL, 0.004, active=True)
    v = (0.0, 0.6, 0.0)
    sets = []
    for n in range(100):                        # 4 ms steps; the velocity turns a corner at step 10
        t = n * 4000
        if n == 10:
            v = (-0.8, 0.0, 0.0)
        sets.append(fm.gains_for(t, v))
    assert sets[:10] == ["healthy"] * 10
    fault = [n for n, s in enumerate(sets) if s == "fault"]
    assert fault == list(range(10, 10 + 38))    # 150 ms from the jump (steps 10..47), then fast again
    # a smooth velocity change (below 5 m/s^2) is no corner; monitor-only never switches
    fm.reset()
    assert all(fm.gains_for(n * 4000, (0.01 * n, 0.0, 0.0)) == "healthy" for n in range(50))
    idle = FaultManager(NOMINAL, 0.004, active=False)
    assert [idle.gains_for(n * 4000, (n % 2, 0.0, 0.0)) for n in range(5)] == ["healthy"] * 5
