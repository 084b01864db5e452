"""Scenario files, the sim schedule they imply, judging, and a real (short) scenario run."""
import json
import math

import pytest

from ground.scenario import AxisValues, Expectations, judge, load_scenario, sim_schedule_yaml
from ground.scenario_cli import main as scenario_main
from mqshared.strict_yaml import ConfigError
from sim.faults import load_fault_schedule
from short_scenario import short_scenario

SHORT = short_scenario("short_hover", extra="expectations:\n  no_crash: true\n  mission_completed: true\n"
                                            "  iae_max: {z: 1.5}\n  max_error_min: {x: 0.0}\n")


def write(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_paper_scenarios_load_and_resolve_their_missions():
    scn, items = load_scenario("configs/scenarios/task1_rigid_ekf.yaml")
    assert scn.name == "task1_rigid_ekf" and scn.duration_s == 30.0 and scn.flight_s == 40.0
    assert [(f.motor, f.loss) for f in scn.faults] == [(1, 0.95), (2, 0.95), (5, 0.5)]
    assert len(items) == 11 and scn.paper.at2fbc.x == 1.4676
    scn4, _ = load_scenario("configs/scenarios/task4_rigid_ekf.yaml")
    assert scn4.initial_yaw_rad == -0.8 and {f.motor for f in scn4.faults} == {1, 3}


@pytest.mark.parametrize("text, needle", [
    (SHORT + "extra: 1\n", "extra: unknown key"),
    (SHORT.replace("run_s: 4.5", "run_s: 2.0"), "run_s: 2 s is shorter than duration_s 4 s"),
    (SHORT.replace("estimator: truth", "estimator: magic"), "estimator: 'magic' is not one of"),
    (SHORT.replace("motor: 4", "motor: 7"), "faults[0].motor: 7 is above the maximum 6"),
    (SHORT + "controller: foo\n", "controller: 'foo' is not one of"),
    (SHORT.replace("  takeoff:", "  tekoff:"), "mission.tekoff: unknown key"),
    ("name: x\nmission: nowhere.yaml\nduration_s: 1\n", "nowhere.yaml: file not found"),
])
def test_bad_scenarios_name_file_and_key(tmp_path, text, needle):
    with pytest.raises(ConfigError) as err:
        load_scenario(write(tmp_path, text))
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert scenario_main(["run", str(write(tmp_path, SHORT + "extra: 1\n"))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mq-scenario: ") and err.count("\n") == 1


@pytest.mark.parametrize("transport", ["udp", "inprocess"])
def test_a_gains_file_the_vehicle_refuses_is_its_one_line_at_once(tmp_path, capsys, transport):
    """The vehicle program exits 2 on a bad gains value: the run says why (its own line), exit
    2, without waiting out the 15 s HEARTBEAT timeout."""
    gains = open("configs/controllers/at2fbc.yaml").read()
    assert "\nc3_phi:" in gains
    write(tmp_path, "\n".join("c3_phi: -5" if line.startswith("c3_phi:") else line
                              for line in gains.splitlines()) + "\n", "bad_gains.yaml")
    path = write(tmp_path, SHORT + "gains: bad_gains.yaml\n")
    rc = scenario_main(["run", str(path), "--out", str(tmp_path / "out"), "--no-figures",
                        "--transport", transport])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert "exited with code 2" in err and "c3_phi: -5.0 is below the minimum" in err


def test_schedule_is_on_absolute_sim_time(tmp_path):
    scn, _ = load_scenario(write(tmp_path, SHORT + "plant_changes:\n  - {t_s: 1.0, mass_scale: 1.2}\n"))
    path = write(tmp_path, sim_schedule_yaml(scn), "sched.yaml")
    schedule = load_fault_schedule(path)
    assert [(e.t_s, e.motor, e.loss) for e in schedule.faults] == [(2.5, 4, 0.2)]
    assert [(c.t_s, c.mass_scale, c.inertia_scale) for c in schedule.plant_changes] == [(1.5, 1.2, 1.0)]


def test_judge_max_and_min_forms():
    exp = Expectations(no_crash=True, mission_completed=True, iae_max=AxisValues(x=1.0),
                       max_error_min=AxisValues(y=5.0))
    iae = {a: 0.5 for a in ("x", "y", "z", "phi", "theta", "psi")}
    err = dict(iae, y=6.0)
    checks = {c["name"]: c["passed"] for c in judge(exp, iae, err, crashed=False, completed=True)}
    assert checks == {"no_crash": True, "mission_completed": True, "iae_max.x": True, "max_error_min.y": True}
    bad = {c["name"]: c["passed"] for c in judge(exp, dict(iae, x=math.nan), dict(err, y=1.0), True, False)}
    assert not any(bad.values())
    planar = Expectations(max_horizontal_error=1.0)
    assert [c["passed"] for c in judge(planar, iae, err, False, True, 0.9)] == [True, True]
    assert [c["passed"] for c in judge(planar, iae, err, False, True, 1.1)] == [True, False]
    assert [c["passed"] for c in judge(planar, iae, err, False, True, None)] == [True, False]


@pytest.mark.e2e
@pytest.mark.timeout(180)
def test_short_scenario_flies_judges_and_repeats_exactly(tmp_path):
    path = write(tmp_path, SHORT)
    reports = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        if k == 1:      # a folder used before: its old sim summary must not end the new run early
            out.mkdir()
            (out / "sim_summary.json").write_text('{"time_s": 99.0, "crashed": false}\n')
        assert scenario_main(["run", str(path), "--out", str(out), "--no-figures"]) == 0
        reports.append(json.loads((out / "report.json").read_text()))
        assert (out / "flight.tlog").stat().st_size > 10_000
    r = reports[0]
    assert r["passed"] and not r["crashed"] and r["completed"] and r["mission_start_s"] == 0.5
    assert r["items_reached"] == list(range(r["items"]))
    # The report states a real-time factor; how fast it is is bench/pair.py's figure, not a
    # test's (under load it fell to 0.48 here, a flake, not a defect).
    assert math.isfinite(r["rtf"]) and r["rtf"] > 0.0
    assert 0.0 < r["iae"]["x"] < 1.0 and r["max_abs_error"]["z"] < 0.5
    assert {c["name"] for c in r["expectations"]} == {"no_crash", "mission_completed", "iae_max.z",
                                                      "max_error_min.x"}
    # Same scenario, same seed: the same flight, whatever the wall-clock timing was.
    assert reports[1]["iae"] == r["iae"] and reports[1]["max_abs_error"] == r["max_abs_error"]


@pytest.mark.parametrize("name", ["task1_rigid_ekf", "task1_rigid_truth"])
def test_task1_scenarios_meet_their_stated_expectations(tmp_path, name):
    """The README's main demo (and its truth twin) must hold what its file claims: a gain change
    that worsens any axis beyond the stated limit fails here, not only in `make demo`."""
    out = tmp_path / name
    rc = scenario_main(["run", f"configs/scenarios/{name}.yaml", "--out", str(out), "--no-figures"])
    r = json.loads((out / "report.json").read_text())
    failed = [c for c in r["expectations"] if not c["passed"]]
    assert rc == 0 and r["passed"] and not failed, failed
    assert r["completed"] and not r["crashed"] and r["items_reached"] == list(range(r["items"]))
