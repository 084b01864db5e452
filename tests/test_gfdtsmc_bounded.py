"""GFDTSMC's bounded variant (issue 12): Table 2's form untouched, why the law needs more than
AT2FBC's bounds, and that configs/controllers/gfdtsmc_bounded.yaml loads and flies Task 1.

Flights are in-process on exact state (tests/closed_loop.py), rigid plant, the paper's faults.
"""
import dataclasses
import math

import closed_loop as cl
from autopilot.control import make_controller
from autopilot.settings import load_gains
from autopilot.topics import Reference, StateEstimate
from conftest import ROOT
from mqshared.airframe import load_airframe
from mqshared.rotations import quat_from_euler

NOMINAL = load_airframe(ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
BOUNDED = ROOT / "configs" / "controllers" / "gfdtsmc_bounded.yaml"

# U1..U4 (float.hex) after steps 0, 1, 10 and 59 of the input sequence below, computed with
# gfdtsmc.py as it was before the bounded options existed (commit 2c82908), Table 2's gains.
# 25 of the 120 position parts in the sequence are tilt-clipped, so both branches are covered.
TABLE2_BEFORE = {
    0: ("0x1.96e7fa4c4b0f4p+4", "0x1.5d692e3e9dbe9p-5", "-0x1.d74513998afdfp-7", "-0x1.c01fb1bb2f3ebp-8"),
    1: ("0x1.a98127e537510p+4", "0x1.4b591354b8ce2p-4", "-0x1.9db9026dbfc5dp-6", "-0x1.bee95c41afb26p-7"),
    10: ("0x1.e0b8ddcddf7f0p+4", "0x1.7201d9310faf8p-2", "-0x1.e31ef069d9454p-5", "-0x1.2e14679eedb58p-4"),
    59: ("0x1.e01823efe0761p+4", "-0x1.dc46668e0cdfbp-2", "0x1.9a3464721ca54p-3", "-0x1.8e0deafe789ebp-2"),
}


def _inputs(k: int):
    t = k * 0.004
    e = (0.05 * math.sin(0.3 * k), -0.04 * math.cos(0.2 * k), 0.2 + 0.01 * k)
    est = StateEstimate(int(t * 1e6), (1.5 * math.sin(0.1 * k), -6.0 + 0.2 * k, -3.0 + 0.3 * math.cos(0.1 * k)),
                        (0.4, -0.3 * math.sin(0.2 * k), 0.1), quat_from_euler(*e), e,
                        (0.2 * math.cos(0.4 * k), -0.1, 0.05), (0.2, -0.1, 0.05))
    ref = Reference(int(t * 1e6), (0.0, 0.0, -3.0), (0.8, 0.0, 0.0), (0.0, 0.0, 0.0), 0.2)
    return t, est, ref


def test_table2_form_is_bit_for_bit_what_it_was():
    ctl = make_controller("gfdtsmc", NOMINAL, load_gains("gfdtsmc"))
    for k in range(60):
        t, est, ref = _inputs(k)
        u = ctl.update(t, 0.004, est, ref)
        if k in TABLE2_BEFORE:
            assert tuple(x.hex() for x in (u.thrust_n, u.roll_nm, u.pitch_nm, u.yaw_nm)) == TABLE2_BEFORE[k], k


def _yaw_offset(gains, d_nm: float = 0.3, t_end_s: float = 20.0) -> float:
    """psi - psi_ref at the end of a yaw-only hover (psi'' = (U4 + d) / Iz, d unknown to the law)."""
    ctl = make_controller("gfdtsmc", NOMINAL, gains)
    iz, psi, r, dt = NOMINAL.inertia_kg_m2[2], 0.0, 0.0, 0.004
    for k in range(int(t_end_s / dt)):
        est = StateEstimate(k * 4000, (0.0, 0.0, -3.0), (0.0, 0.0, 0.0), quat_from_euler(0.0, 0.0, psi),
                            (0.0, 0.0, psi), (0.0, 0.0, r), (0.0, 0.0, r))
        u = ctl.update(k * dt, dt, est, Reference(k * 4000, (0.0, 0.0, -3.0), (0.0,) * 3, (0.0,) * 3, 0.0))
        r += dt * (u.yaw_nm + d_nm) / iz
        psi += dt * r
    return psi


def _standing_s(g, accel: float) -> float:
    """s where the Table 2 law stops (u' = 0) while the plant is at rest and the model believes
    s' = -accel: eps sigma + eta |sigma|^(1/3) sgn(sigma) = grad accel, by bisection."""
    ps, pr = g.m_prime / g.n_prime, g.m_exp / g.n_exp

    def residual(s):
        sigma = -accel + g.alpha_fa * s + g.beta_fa * s ** ps
        grad = g.alpha_fa + g.beta_fa * ps * s ** (ps - 1.0)
        return g.eps_fa * sigma + g.eta_fa * math.copysign(abs(sigma) ** pr, sigma) - grad * accel

    lo, hi = 1e-9, 10.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if residual(lo) * residual(mid) <= 0.0 else (mid, hi)
    return lo


def test_table2_law_holds_an_unknown_torque_only_with_a_standing_error_the_integral_removes():
    # s' is the nominal model's, so an unknown torque d leaves the law at a standing s; for small
    # signals u -> -(F + k s) / G with k = eps alpha / (eps + alpha) (Table 2, psi: 7.5 /s).
    table2, d = load_gains("gfdtsmc"), 0.3
    accel = d / NOMINAL.inertia_kg_m2[2]
    standing = _standing_s(table2, accel) / table2.c_psi          # e_psi = s / c_psi at rest
    assert abs(_yaw_offset(table2, d) - standing) < 1e-3 * standing
    k = table2.eps_fa * table2.alpha_fa / (table2.eps_fa + table2.alpha_fa)
    assert abs(standing - accel / k) < 0.15 * standing
    assert abs(_yaw_offset(load_gains("gfdtsmc", BOUNDED), d)) < 0.01 * standing


def test_the_bounded_config_loads_with_at2fbcs_envelope():
    g, at = load_gains("gfdtsmc", BOUNDED), load_gains("at2fbc")
    assert (g.tilt_max, g.rate_max) == (at.tilt_max, at.rate_max)
    # The roll/pitch loop's small-signal stiffness is AT2FBC's rate-loop gain.
    assert g.eps_ua * g.alpha_ua / (g.eps_ua + g.alpha_ua) == at.k1_phi == at.k1_theta
    assert (g.eps_ua + g.alpha_ua) * 0.004 < 2.0        # forward Euler of u at 250 Hz stays stable


def test_at2fbcs_bounds_alone_do_not_keep_table2s_law_up_after_the_faults():
    table2 = load_gains("gfdtsmc")
    bounds_only = dataclasses.replace(table2, tilt_max=0.12, rate_max=0.17)
    f = cl.fly("gfdtsmc", gains=bounds_only, faults=cl.TASK1_FAULTS)
    assert f.crashed and 15.0 < f.t[-1] < 20.0
    stiff = dataclasses.replace(bounds_only, alpha_ua=200.0, eps_ua=200.0)
    assert not cl.fly("gfdtsmc", gains=stiff, faults=cl.TASK1_FAULTS).crashed


def test_mq_scenario_run_flies_a_variant_with_its_gains_file(tmp_path):
    import json

    from ground.scenario_cli import main as scenario_main
    from short_scenario import short_scenario
    path = tmp_path / "s.yaml"
    path.write_text(short_scenario("short_hover"))
    out = tmp_path / "run"
    assert scenario_main(["run", str(path), "--controller", "gfdtsmc_bounded", "--transport", "inprocess",
                          "--out", str(out), "--no-figures"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["controller"] == "gfdtsmc" and report["gains"] == str(BOUNDED)
    assert not report["crashed"] and report["completed"]
