"""AT2FBC keeps Task 1's path after the faults on real sensors, for noise seeds that used to lose it.

The flight is mq-scenario's on configs/scenarios/task1_rigid_ekf.yaml (the sim with
sensors on and the scenario's fault schedule, the vehicle with EKF, navigator, AT2FBC
and allocator) over the in-process transport (mqharness), which gives the UDP pair's
flight; IAE over the 30 s mission as the report computes it. With the previous gains
(k21 = k31 = 60, c3 = 6, tilt 0.1 rad, rate 0.15 rad/s, sigma-modification everywhere)
seed 5 drifted 15 m west (y IAE 84) and seed 9 alike (y IAE 83); now x 9.4 / y 4.0 and
x 8.7 / y 5.1. `python bench/task1_seeds.py` prints all five seeds of the brief.
"""
import json

import numpy as np
import pytest

from conftest import ROOT as REPO_ROOT
from ground.flightlog import extract
from ground.report import tracking_errors
from ground.scenario_cli import main as scenario_main
from ground.tlog import read_tlog


@pytest.mark.e2e
@pytest.mark.timeout(90)
@pytest.mark.parametrize("seed", [5, 9])
def test_task1_faults_on_the_ekf_keep_the_path(seed, tmp_path):
    scenario_main(["run", str(REPO_ROOT / "configs" / "scenarios" / "task1_rigid_ekf.yaml"), "--seed", str(seed),
                   "--transport", "inprocess", "--no-figures", "--out", str(tmp_path)])
    r = json.loads((tmp_path / "report.json").read_text())
    assert not r["crashed"]
    assert r["iae"]["x"] < 15.0 and r["iae"]["y"] < 15.0, r["iae"]
    assert r["max_abs_error"]["x"] < 2.5 and r["max_abs_error"]["y"] < 2.5, r["max_abs_error"]
    t, err = tracking_errors(extract(read_tlog(tmp_path / "flight.tlog")))
    end = r["window_s"][1]
    psi_off = float(np.mean(err[(t >= end - 5.0) & (t <= end), 5]))
    assert abs(psi_off) < 0.01            # the yaw offset after the faults is learned
