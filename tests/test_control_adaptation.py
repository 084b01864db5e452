"""AT2FBC's adaptive laws (Eqs. 32-33) and the leakage options: exact unit checks and one closed loop.

leakage 0 is the paper's sigma-modification; leakage 1 is switching-sigma
(Ioannou & Tsakalis 1986), which leaks theta_i only outside ||theta_i|| <= M0_i.
The closed loop is the yaw half of the brief: after the coaxial rotor 5 loses
half its effectiveness the yaw torque balance shifts by ~0.27 N m, and
sigma-modification holds that with a standing error s = d / (k41 + |alpha|^2 /
sigma_theta), while switching-sigma learns it and the error goes to zero.
"""
import dataclasses

import numpy as np
import pytest

import closed_loop as cl
from autopilot.control import make_controller
from autopilot.settings import load_gains
from conftest import ROOT as REPO_ROOT
from autopilot.topics import Reference, StateEstimate
from mqshared.airframe import load_airframe
from mqshared.rotations import quat_from_euler

NOMINAL = load_airframe(REPO_ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
DT = 0.004


def at_hover(yaw=0.2):
    """est == ref at hover: every surface is 0, so Eq. (32) reduces to its leak."""
    est = StateEstimate(0, (0.0, 0.0, -3.0), (0.0, 0.0, 0.0), quat_from_euler(0.0, 0.0, yaw),
                        (0.0, 0.0, yaw), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    return est, Reference(0, (0.0, 0.0, -3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), yaw)


def moving(k):
    """A reference that keeps every surface busy (for comparing two laws step by step)."""
    est, ref = at_hover()
    return est, dataclasses.replace(ref, p_W_m=(0.3 * np.sin(0.05 * k), -0.2, -3.0 - 0.1 * np.cos(0.03 * k)),
                                    yaw_rad=0.2 + 0.1 * np.sin(0.02 * k))


def test_defaults_of_the_options_are_the_papers_form():
    table1 = load_gains("at2fbc", REPO_ROOT / "configs" / "controllers" / "at2fbc_table1.yaml")
    assert table1.leakage == 0 and (table1.m0_z, table1.m0_att, table1.m0_psi) == (0.0, 0.0, 0.0)


def test_switching_sigma_with_empty_balls_is_sigma_modification():
    """M0 = 0 leaks everywhere: the same law as Eq. (32), bit for bit."""
    g = load_gains("at2fbc")
    paper = make_controller("at2fbc", NOMINAL, dataclasses.replace(g, leakage=0))
    empty = make_controller("at2fbc", NOMINAL, dataclasses.replace(g, leakage=1, m0_z=0.0, m0_att=0.0, m0_psi=0.0))
    a = [paper.update(k * DT, DT, *moving(k)) for k in range(300)]
    b = [empty.update(k * DT, DT, *moving(k)) for k in range(300)]
    assert a == b
    assert paper.diagnostics() == empty.diagnostics()
    assert paper.diagnostics()["theta_norm_psi"] > 0.01


def test_adapt_after_the_answer_gives_the_same_flight_as_inline():
    """The vehicle calls adapt() after answering the sim; update() runs it itself otherwise.
    Either way the same outputs and the same learned state, bit for bit, retunes included."""
    g = load_gains("at2fbc")
    inline = make_controller("at2fbc", NOMINAL, g)
    deferred = make_controller("at2fbc", NOMINAL, g)
    a, b = [], []
    for k in range(300):
        if k == 150:                                  # a live retune between two steps
            inline.set_gains(dataclasses.replace(g, gamma_theta=5.0))
            deferred.set_gains(dataclasses.replace(g, gamma_theta=5.0))
        a.append(inline.update(k * DT, DT, *moving(k)))
        b.append(deferred.update(k * DT, DT, *moving(k)))
        deferred.adapt()
        deferred.adapt()                              # a second call has nothing left to do
    assert a == b
    assert inline.diagnostics() == deferred.diagnostics()
    assert deferred.diagnostics()["theta_norm_z"] > 0.01          # it did learn
    before = inline.diagnostics()["theta_norm_z"]
    inline.update(300 * DT, DT, *moving(300))
    assert inline.diagnostics()["theta_norm_z"] != before         # diagnostics include the last step


def test_switching_sigma_leaks_only_outside_the_ball():
    g = dataclasses.replace(load_gains("at2fbc"), leakage=1, m0_z=10.0, m0_att=10.0, m0_psi=10.0,
                            gamma_theta=50.0, sigma_theta=0.01)
    ctl = make_controller("at2fbc", NOMINAL, g)
    unit = np.ones(25) / 5.0                       # norm 1
    norms = np.array([5.0, 15.0, 30.0, 10.0])       # inside, half-way ramp, beyond 2 M0, on the edge
    ctl._theta[:] = norms[:, None] * unit           # the bank's consequents (no public setter)
    ctl.update(0.0, DT, *at_hover())
    after = np.array([ctl.diagnostics()[f"theta_norm_{c}"] for c in ("z", "phi", "theta", "psi")])
    # leak factor 1 - dt gamma_i sigma (||theta|| / M0 - 1), capped at the full leak
    full = 1.0 - DT * 50.0 * 0.01
    assert after == pytest.approx(norms * np.array([1.0, 1.0 - DT * 50.0 * 0.01 * 0.5, full, 1.0]), rel=1e-12)
    paper = make_controller("at2fbc", NOMINAL, dataclasses.replace(g, leakage=0))
    paper._theta[:] = norms[:, None] * unit
    paper.update(0.0, DT, *at_hover())
    assert [paper.diagnostics()[f"theta_norm_{c}"] for c in ("z", "phi", "theta", "psi")] == \
        pytest.approx(norms * full, rel=1e-12)


def yaw_error_after_coax_fault(gains):
    """Hover at 3 m, yaw 0.2 rad, truth state; rotor 5 at 50 % from 1 s; mean yaw error 8-10 s."""
    f = cl.fly("at2fbc", cl.hold_reference((0.0, 0.0, -3.0), 0.2), 10.0, faults=((1.0, 5, 0.5),),
               start_p_W_m=(0.0, 0.0, -3.0), start_yaw_rad=0.2, gains=gains)
    assert not f.crashed
    late = f.t >= 8.0
    return float(np.mean(f.error("psi")[late])), f.max_abs_error("psi", 1.0)


@pytest.mark.timeout(60)
def test_the_yaw_disturbance_is_learned_without_a_standing_error():
    g = load_gains("at2fbc")
    paper_mean, _ = yaw_error_after_coax_fault(dataclasses.replace(g, leakage=0))
    ours_mean, ours_peak = yaw_error_after_coax_fault(g)
    assert g.leakage == 1
    assert abs(paper_mean) > 0.03            # sigma-modification's standing offset (~0.06 rad)
    assert abs(ours_mean) < 0.003            # switching-sigma: learned
    assert ours_peak < 0.2                   # the transient of the 0.27 N m step
