"""The baselines with AT2FBC's envelope, and AT2FBC without its adaptation (issue 12, part 2).

In-process Task 1 flights on exact state (tests/closed_loop.py), rigid plant, the paper's faults.
"""
import pytest

import closed_loop as cl
from autopilot.settings import load_gains
from conftest import ROOT

GAINS = ROOT / "configs" / "controllers"


def _fly(kind: str, variant: str, faults=cl.TASK1_FAULTS):
    return cl.fly(kind, gains=load_gains(kind, GAINS / f"{variant}.yaml"), faults=faults)


def _max_xy_error(f) -> float:
    return max(f.max_abs_error("x"), f.max_abs_error("y"))


@pytest.mark.parametrize("kind,variant", [("bc", "bc_bounded"), ("ibsmc", "ibsmc_bounded"), ("pid", "pid_bounded"),
                                          ("gfdtsmc", "gfdtsmc_bounded")])
def test_a_bounded_baseline_holds_task1_where_its_table2_form_drifts(kind, variant):
    bounded, table2 = _fly(kind, variant), _fly(kind, kind)
    assert not bounded.crashed and _max_xy_error(bounded) < 3.0
    assert table2.crashed or _max_xy_error(table2) > 20.0


def test_at2fbc_without_adaptation_survives_but_loses_z_and_psi():
    adaptive, fixed = _fly("at2fbc", "at2fbc"), _fly("at2fbc", "at2fbc_noadapt")
    assert not fixed.crashed and _max_xy_error(fixed) < 3.0
    a, f = adaptive.iae(), fixed.iae()
    assert f["z"] > 10 * a["z"] and f["psi"] > 10 * a["psi"]


def test_a_campaign_or_table_names_a_variant_by_its_file():
    from ground.campaign import apply_params
    from ground.scenario import load_scenario
    from mqshared.resources import controller_variants
    variants = controller_variants()
    assert {"bc_bounded", "ibsmc_bounded", "pid_bounded", "gfdtsmc_bounded", "at2fbc_noadapt", "at2fbc_table1",
            "bc"} <= set(variants)
    assert variants["bc_bounded"][0] == "bc" and variants["at2fbc"] == ("at2fbc", GAINS / "at2fbc.yaml")
    scn, _ = load_scenario(ROOT / "configs" / "scenarios" / "task1_rigid_truth.yaml")
    flown = apply_params(scn, {"controller": "bc_bounded"})
    assert flown.controller == "bc" and flown.gains == str(GAINS / "bc_bounded.yaml")
    assert apply_params(scn, {"controller": "bc"}).gains is None


def test_an_unknown_variant_is_refused_before_any_flight():
    from ground.campaign import Campaign, Grid, plan_campaign
    from mqshared.strict_yaml import ConfigError
    c = Campaign(name="x", scenarios=(str(ROOT / "configs" / "scenarios" / "task1_rigid_truth.yaml"),),
                 grid=Grid(controller=("bc_unbounded",)))
    with pytest.raises(ConfigError, match="bc_unbounded"):
        plan_campaign(c, ROOT)
