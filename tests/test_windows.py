"""IAE windows and the kinematic lower bound of the roll and pitch IAE (issue 12, part 3)."""
import json

import numpy as np
import pytest

import closed_loop as cl
from conftest import ROOT
from ground.report import parse_window
from mqshared.metrics import tilt_iae_lower_bound

G = 9.81


def _task1_reference(yaw_rad: float):
    t = np.arange(0.0, 30.0 + 1e-9, 0.02)
    refs = [cl.task1_reference(x, yaw_rad=yaw_rad) for x in t]
    return t, np.array([r.p_W_m for r in refs]), np.array([r.yaw_rad for r in refs])


def test_the_bound_is_the_reference_velocitys_total_variation_over_g():
    t, p, yaw = _task1_reference(0.0)
    # x legs at 0.8 m/s start and stop twice (3.2 m/s in all), y legs at 0.6 m/s (2.4 m/s).
    assert tilt_iae_lower_bound(t, p, yaw, 0.0, 30.0) == pytest.approx({"phi": 2.4 / G, "theta": 3.2 / G})
    # From 15 s: the corner at 15 s itself, then 20 and 25 s.
    assert tilt_iae_lower_bound(t, p, yaw, 15.0, 30.0) == pytest.approx({"phi": 1.8 / G, "theta": 1.6 / G})


def test_no_flight_beats_the_bound():
    flight = cl.fly("at2fbc", faults=cl.TASK1_FAULTS)
    t, p, yaw = _task1_reference(0.2)
    for t0 in (0.0, 15.0):
        bound, iae = tilt_iae_lower_bound(t, p, yaw, t0, 30.0), flight.iae(t0, 30.0)
        assert iae["phi"] > bound["phi"] and iae["theta"] > bound["theta"]


@pytest.mark.parametrize("text", ["15", "a:b", "30:15", "-1:5", "nan:3", "0:inf"])
def test_a_bad_window_is_one_line(text):
    with pytest.raises(ValueError, match="window"):
        parse_window(text)


def test_mq_gcs_report_takes_a_window_after_the_mission_start(capsys):
    from ground.cli import main
    tlog = str(ROOT / "tests" / "data" / "task1_view.tlog")
    assert main(["report", tlog, "--window", "15:20", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["duration_s"] == pytest.approx(5.0) and r["t0_s"] == pytest.approx(r["mission_start_s"] + 15.0)
    assert set(r["tilt_iae_bound"]) == {"phi", "theta"}
    assert main(["report", tlog, "--window", "15:20", "--t0", "3"]) == 2
    assert "replaces" in capsys.readouterr().err
