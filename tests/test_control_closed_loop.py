"""In-process closed loops on the simulator's plant (tests/closed_loop.py): truth state, no noise.

Control at 250 Hz, physics at 1 kHz. Numbers asserted are the measured behaviour
with margin (bench/task1_inprocess.py prints the full IAE table).
"""
import dataclasses

import numpy as np
import pytest

import closed_loop as cl
from autopilot.allocation import AllocatorConfig
from autopilot.settings import load_gains

STEPS = [("x", 1.0), ("y", 1.0), ("z", -1.0), ("psi", 0.2)]


@pytest.mark.parametrize("name", ["at2fbc", "pid"])
def test_hover_holds(name):
    f = cl.fly(name, cl.hold_reference((0.0, 0.0, -3.0), 0.0), 5.0, start_p_W_m=(0.0, 0.0, -3.0))
    assert not f.crashed
    assert max(f.max_abs_error(a) for a in ("x", "y", "z")) < 0.01
    assert max(f.max_abs_error(a) for a in ("phi", "theta", "psi")) < 0.01


@pytest.mark.parametrize("name", ["at2fbc", "pid", "bc", "gfdtsmc"])
@pytest.mark.parametrize("axis, step", STEPS)
def test_steps_settle_without_overshoot(name, axis, step):
    f = cl.fly_step(name, axis, step, t_end_s=8.0)
    m = cl.step_metrics(f, axis, step)
    assert not f.crashed
    assert m.overshoot <= 0.20
    assert m.settle_s < 5.0                   # within 5 % of the step
    assert m.final_error < 0.02 * abs(step)


def test_ibsmc_steps_converge():
    """Reported, not held to 20 %: Table 2's switching gains overshoot ~50 % here."""
    for axis, step in STEPS:
        f = cl.fly_step("ibsmc", axis, step, t_end_s=8.0)
        assert not f.crashed and cl.step_metrics(f, axis, step).final_error < 0.05 * abs(step)


# Task 1, healthy (DESIGN 6): per-axis IAE bounds (measured + ~30 % margin).
HEALTHY_IAE = {
    "at2fbc": {"x": 6.5, "y": 4.5, "z": 0.1, "phi": 0.7, "theta": 0.8, "psi": 0.15},
    "pid": {"x": 4.2, "y": 3.1, "z": 0.5, "phi": 0.7, "theta": 0.8, "psi": 0.11},
    "bc": {"x": 2.2, "y": 1.6, "z": 0.18, "phi": 0.8, "theta": 1.0, "psi": 0.04},
    "ibsmc": {"x": 2.2, "y": 1.6, "z": 0.32, "phi": 1.2, "theta": 1.4, "psi": 0.1},
    "gfdtsmc": {"x": 4.2, "y": 3.2, "z": 0.21, "phi": 0.6, "theta": 0.7, "psi": 0.3},
}


@pytest.mark.parametrize("name", sorted(HEALTHY_IAE))
def test_task1_healthy(name):
    f = cl.fly(name)
    assert not f.crashed and not f.on_ground_end
    iae = f.iae()
    for axis, bound in HEALTHY_IAE[name].items():
        assert iae[axis] < bound, (axis, iae[axis])


def test_task1_healthy_on_the_paper_model():
    f = cl.fly("at2fbc", model="paper")
    assert not f.crashed
    iae = f.iae()
    assert iae["x"] < 6.5 and iae["y"] < 4.5 and iae["z"] < 0.1 and iae["psi"] < 0.15


def thrust_shares(f, t_s):
    """True thrust per rotor at time t_s with Task 1's faults applied."""
    k = int(np.searchsorted(f.t, t_s))
    kt = np.array([7e-7] * 4 + [8e-6] * 2)
    eff = np.array([0.05, 0.05, 1.0, 1.0, 0.5, 1.0])
    thrust = eff * kt * f.w[k] ** 2
    return thrust, f.w[k]


def test_task1_with_faults_stays_airborne_and_on_the_path():
    """The acceptance case: beta1 = beta2 = 0.95, beta5 = 0.5 at t = 15 s, AT2FBC, rigid plant.

    Measured (truth state): IAE x 7.72, y 3.81, z 0.20, psi 0.22; max |e| x 1.60 m (the 20 s
    corner, where roll and pitch both need their weak side), y 0.56 m, z 0.13 m.
    """
    f = cl.fly("at2fbc", faults=cl.TASK1_FAULTS)
    assert not f.crashed and not f.on_ground_end
    assert f.t[-1] == pytest.approx(30.0)
    assert f.max_abs_error("x", 1.0) < 2.0 and f.max_abs_error("y", 1.0) < 0.8
    assert f.max_abs_error("z", 1.0) < 0.2
    assert max(f.max_abs_error("phi"), f.max_abs_error("theta")) < 0.2
    # yaw: the fault's 0.27 N m step costs 0.12 rad, then switching-sigma learns it
    # (sigma-modification would hold a 0.06 rad offset, tests/test_control_adaptation.py)
    assert f.max_abs_error("psi", 15.0) < 0.2 and f.max_abs_error("psi", 18.0) < 0.01
    assert abs(float(np.mean(f.error("psi")[f.t >= 25.0]))) < 1e-3
    iae = f.iae()
    assert iae["x"] < 9.5 and iae["y"] < 5.0 and iae["z"] < 0.3 and iae["psi"] < 0.3
    # The pair ends up carrying most of the weight and balancing yaw (0.5 W5^2 ~ W6^2).
    thrust, w = thrust_shares(f, 29.9)
    assert thrust[4:].sum() / thrust.sum() > 0.85
    assert w[4] / w[5] == pytest.approx(np.sqrt(2.0), rel=0.1)


def test_task1_with_faults_needs_the_momentum_nulling():
    """Without it (equal split between the peripheral pairs) the same flight is lost."""
    f = cl.fly("at2fbc", faults=cl.TASK1_FAULTS, allocator_config=AllocatorConfig(null_momentum="off"))
    assert f.crashed or f.max_abs_error("x", 1.0) > 10.0


def test_hover_with_task1_faults_on_the_paper_model():
    faults = ((2.0, 1, 0.95), (2.0, 2, 0.95), (2.0, 5, 0.5))
    f = cl.fly("at2fbc", cl.hold_reference((0.0, 0.0, -3.0), 0.2), 8.0, model="paper", faults=faults,
               start_p_W_m=(0.0, 0.0, -3.0), start_yaw_rad=0.2)
    assert not f.crashed
    assert max(f.max_abs_error("x"), f.max_abs_error("y")) < 0.1 and f.max_abs_error("z") < 0.25


@pytest.mark.parametrize("channel", ["phi", "theta"])
def test_wrong_surface_signs_run_away(channel):
    """DESIGN 4 erratum 2 in flight: flipped c1, c2 diverge from a 0.5 m offset; ours converge."""
    g = load_gains("at2fbc")
    wrong = dataclasses.replace(g, **{f"c1_{channel}": -getattr(g, f"c1_{channel}"),
                                      f"c2_{channel}": -getattr(g, f"c2_{channel}")})
    axis = "y" if channel == "phi" else "x"
    for gains, converges in ((g, True), (wrong, False)):
        f = cl.fly("at2fbc", cl.hold_reference((0.0, 0.0, -3.0), 0.0), 6.0,
                   start_p_W_m=(0.5, 0.5, -3.0), gains=gains)
        final = abs(f.error(axis)[-1])
        assert (final < 0.02) if converges else (final > 3.0)
