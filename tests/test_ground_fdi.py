"""The report's fdi block, its expectations and the effectiveness figure (ground/fdi_report.py, fdi_plot.py)."""
import numpy as np
import pytest

from ground.fdi_report import fdi_block, judge_fdi
from ground.flightlog import FlightLog
from ground.scenario import load_scenario
from mqshared.resources import config_path


def _log():
    t = np.arange(0.0, 40.0, 0.1)
    k = np.ones((len(t), 6))
    k[t >= 18.1, 0] = 0.3                    # rotor 1: first estimate off, then within 0.05 from 18.6
    k[t >= 18.6, 0] = 0.07
    k[t >= 25.0, 3] = 0.8                    # rotor 4: drifts without a fault
    log = FlightLog(eff_t_s=t, eff=k)
    log.losses = [(18.0, 1, 0.95)]
    log.events = [(18.05, "Motor 1 lost: effectiveness 0.30"), (26.0, "Motor 4 degraded: effectiveness 0.80"),
                  (1.0, "Motor 2 degraded: effectiveness 0.80")]       # before the mission: not counted
    return log


def test_fdi_block_per_rotor():
    block = fdi_block(_log(), t0_s=3.0)
    m1 = block["1"]
    assert m1["beta"] == 0.95 and m1["fault_t_s"] == 15.0
    assert m1["beta_hat"] == pytest.approx(0.93)
    assert m1["detection_delay_s"] == pytest.approx(0.05)
    assert m1["time_to_0_05_s"] == pytest.approx(0.6, abs=1e-6)
    assert m1["false_alarms"] == 0
    assert block["4"]["false_alarms"] == 1 and block["4"]["beta"] == 0.0 and block["4"]["fault_t_s"] is None
    assert block["2"]["false_alarms"] == 1       # a decision about a rotor without a fault counts, whenever


def test_fdi_expectations_are_judged():
    checks = {c["name"]: c for c in judge_fdi(fdi_block(_log(), 3.0), max_delay_s=0.2, max_error=0.05)}
    assert checks["fdi_max_delay_s.motor1"]["passed"]
    assert checks["fdi_max_error.motor1"]["passed"]
    assert not checks["fdi_false_alarms"]["passed"] and checks["fdi_false_alarms"]["value"] == 2
    assert judge_fdi(fdi_block(_log(), 3.0), None, None) == []


def test_ftc_scenario_loads_with_its_expectations():
    scn, _ = load_scenario(config_path("scenarios", "task1_rigid_truth_ftc.yaml"))
    assert scn.ftc is True
    assert scn.expectations.fdi_max_delay_s == 0.2 and scn.expectations.fdi_max_error == 0.05


def test_effectiveness_figure_is_drawn(tmp_path):
    pytest.importorskip("matplotlib")
    from ground.fdi_plot import plot_effectiveness
    path = plot_effectiveness(_log(), 3.0, tmp_path)
    assert path.name == "effectiveness.png" and path.stat().st_size > 10_000


def test_gcs_status_shows_the_estimate_beside_the_true_faults():
    from ground.telemetry import Tracker
    from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SIM_COMPONENT, SYSTEM_ID, mavlink
    ap = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    sim = mavlink.MAVLink(None, SYSTEM_ID, SIM_COMPONENT)
    parser = mavlink.MAVLink(None)
    tracker = Tracker()
    frames = [mavlink.MAVLink_named_value_float_message(1000, f"MOT{i}_EFF".encode(), 0.05 if i == 1 else 1.0)
              .pack(ap) for i in range(1, 7)]
    frames += [mavlink.MAVLink_param_value_message(f"SIM_MOT{i}_LOSS".encode(), 0.95 if i == 1 else 0.0,
                                                   mavlink.MAV_PARAM_TYPE_REAL32, 22, i).pack(sim)
               for i in range(1, 7)]
    for f in frames:
        tracker.feed(parser.parse_char(f))
    line = tracker.status_lines()[-1]
    assert line.startswith("rotor effectiveness 1..6: estimated 0.05 1.00")
    assert "true (1 - SIM_MOTn_LOSS) 0.05 1.00" in line
