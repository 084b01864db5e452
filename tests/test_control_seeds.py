"""AT2FBC keeps Task 1's path after the faults on real sensors, for noise seeds that used to lose it.

The flight is bench/task1_seeds.py's: the sim (sensors on, the scenario's fault
schedule) and the vehicle (EKF, navigator, AT2FBC, allocator) in one process,
exchanging the lockstep link's HIL datagrams; IAE over the 30 s mission as
mq-scenario reports it. With the previous gains (k21 = k31 = 60, c3 = 6, tilt
0.1 rad, rate 0.15 rad/s, sigma-modification everywhere) seed 5 drifted 15 m
west (y IAE 84) and seed 9 alike (y IAE 83); now x 9.4 / y 4.0 and x 8.7 /
y 5.1. `python bench/task1_seeds.py` prints all five seeds of the brief.
"""
import importlib.util
import sys

import pytest

from conftest import ROOT as REPO_ROOT

_spec = importlib.util.spec_from_file_location("task1_seeds", REPO_ROOT / "bench" / "task1_seeds.py")
task1_seeds = importlib.util.module_from_spec(_spec)
sys.modules["task1_seeds"] = task1_seeds      # bench/ is not a package; dataclasses need the module
_spec.loader.exec_module(task1_seeds)


@pytest.mark.timeout(60)
@pytest.mark.parametrize("seed", [5, 9])
def test_task1_faults_on_the_ekf_keep_the_path(seed):
    r = task1_seeds.fly(task1_seeds.Job(seed=seed))
    assert not r.crashed
    assert r.iae["x"] < 15.0 and r.iae["y"] < 15.0, r.iae
    assert r.max_abs["x"] < 2.5 and r.max_abs["y"] < 2.5, r.max_abs
    assert abs(r.psi_off) < 0.01            # the yaw offset after the faults is learned
