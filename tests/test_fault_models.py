"""The scenario's fault_model: what the paper's Box 1 does to Task 1 when applied literally (issue 12).

In-process flights on exact state (tests/closed_loop.py), AT2FBC on the rigid plant.
"""
import closed_loop as cl


def test_literal_box1_faults_leave_task1_within_one_percent_of_healthy():
    healthy = cl.fly("at2fbc").iae()
    literal = cl.fly("at2fbc", faults=cl.TASK1_FAULTS, fault_model="box1_literal").iae()
    physical = cl.fly("at2fbc", faults=cl.TASK1_FAULTS).iae()
    for axis in cl.AXES:
        assert abs(literal[axis] - healthy[axis]) <= 0.01 * healthy[axis], axis
    assert physical["x"] > 1.3 * healthy["x"] and physical["z"] > 2.0 * healthy["z"]   # the real faults show


def test_hover_bias_is_a_constant_offset_that_the_integrating_controller_absorbs():
    healthy = cl.fly("at2fbc").iae()
    biased = cl.fly("at2fbc", faults=cl.TASK1_FAULTS, fault_model="hover_bias").iae()
    assert biased["z"] > 1.3 * healthy["z"] and biased["psi"] > 1.3 * healthy["psi"]
    assert abs(biased["x"] - healthy["x"]) < 0.05 * healthy["x"]


def test_a_scenario_names_the_nominal_airframe_and_the_fault_model(tmp_path):
    import pytest
    from ground.scenario import load_scenario
    from mqshared.strict_yaml import ConfigError
    from conftest import ROOT
    scn, _ = load_scenario(ROOT / "configs" / "scenarios" / "task1_paper_truth.yaml")
    assert scn.nominal_airframe.endswith("nominal_airframe_eq2.yaml") and scn.fault_model == "rotor"
    src = (ROOT / "configs" / "scenarios" / "task1_paper_truth.yaml").read_text()
    bad = tmp_path / "s.yaml"
    bad.write_text(src.replace("../missions/", str(ROOT / "configs" / "missions") + "/")
                   .replace("../autopilot/nominal_airframe_eq2.yaml", "nope.yaml"))
    with pytest.raises(ConfigError, match="nominal_airframe: .*not found"):
        load_scenario(bad)
    bad.write_text(src.replace("../missions/", str(ROOT / "configs" / "missions") + "/")
                   .replace("model: paper\n", "model: paper\nfault_model: box2\n"))
    with pytest.raises(ConfigError, match="fault_model"):
        load_scenario(bad)


def test_the_paper_plant_flies_task1_with_its_own_spin_signs(tmp_path):
    """Before the nominal file stated Eq. (2)'s signs, every controller lost the path here (x IAE 1244)."""
    import json
    from ground.scenario_cli import main
    assert main(["run", "task1_paper_truth", "--transport", "inprocess", "--no-figures", "--out", str(tmp_path)]) == 0
    r = json.loads((tmp_path / "report.json").read_text())
    assert r["nominal_airframe"].endswith("nominal_airframe_eq2.yaml") and r["iae"]["x"] < 6.0
