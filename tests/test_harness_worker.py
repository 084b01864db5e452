"""The long-lived harness worker (mqharness/worker.py, ground/campaign_worker.py): run after run in
one program, each the same flight as a fresh program's; a worker that dies is noticed and its run
flown again."""
import json
import signal
import subprocess
import sys

import pytest

from ground import campaign_run
from ground.campaign import load_campaign
from ground.campaign_worker import HarnessWorker
from ground.scenario import load_scenario
from ground.scenario_run import RunOptions, run_scenario
from short_scenario import short_scenario
from test_harness import TIMINGS, vehicle_frames

FIRST = short_scenario("worker_first", hold_s=0.5, duration_s=2.0, run_s=2.5, estimator="ekf", noise=True, seed=3,
                       start_at_s=2.5, faults=((1.0, 2, 0.6),))
SECOND = short_scenario("worker_second", hold_s=0.5, duration_s=3.0, run_s=3.5, estimator="ekf", noise=True,
                        seed=7, start_at_s=2.5, faults=((1.5, 4, 0.3),))


def _fly(tmp_path, name, text, harness=None):
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    scn, items = load_scenario(path)
    out = tmp_path / name
    report = run_scenario(scn, items, RunOptions(out, figures=False, transport="inprocess", harness=harness))
    return {k: v for k, v in report.items() if k not in TIMINGS}, vehicle_frames(out / "flight.tlog")


@pytest.mark.e2e
@pytest.mark.timeout(180)
def test_a_run_after_another_in_the_worker_is_the_fresh_programs_flight(tmp_path):
    worker = HarnessWorker()
    try:
        _fly(tmp_path, "first", FIRST, worker.launch)
        pid = worker.proc.pid
        after = _fly(tmp_path, "after", SECOND, worker.launch)
        assert worker.proc.pid == pid and worker.crashes == 0      # the same program flew both
    finally:
        worker.close()
    assert worker.proc is None
    fresh = _fly(tmp_path, "fresh", SECOND)
    after[0]["source"] = fresh[0]["source"]     # the scenario file's path (the same text)
    assert after[0] == fresh[0]
    assert len(fresh[1]) > 500 and after[1] == fresh[1]


def test_the_worker_answers_a_bad_run_and_serves_the_next_until_its_input_ends(tmp_path):
    requests = "".join(json.dumps({"argv": argv, "log": str(tmp_path / f"{k}.log")}) + "\n"
                       for k, argv in enumerate((["--bogus"], ["--sim", "--seed", "-3"])))
    out = subprocess.run([sys.executable, "-m", "mqharness.worker"], input=requests, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == ['{"exit": 2}', '{"exit": 2}']
    for k in range(2):
        log = (tmp_path / f"{k}.log").read_text()
        assert log.startswith("mq-harness: ") and "Traceback" not in log


class _DiesOnce(HarnessWorker):
    """Its program is killed (SIGKILL) as the first run starts flying."""
    killed = 0

    def launch(self, argv, out_dir):
        run = super().launch(argv, out_dir)
        if not self.killed:
            release = run.release

            def release_and_die():
                release()
                self.killed += 1
                self.proc.send_signal(signal.SIGKILL)
            run.release = release_and_die
        return run


@pytest.mark.e2e
@pytest.mark.timeout(180)
def test_a_run_whose_worker_died_is_flown_again_by_a_new_one(tmp_path, monkeypatch):
    (tmp_path / "s.yaml").write_text(SECOND)
    (tmp_path / "c.yaml").write_text("name: once\nscenarios: [s.yaml]\ngrid: {seed: [7]}\n")
    plan = load_campaign(tmp_path / "c.yaml")
    worker = _DiesOnce()
    monkeypatch.setattr(campaign_run, "_worker", lambda: worker)
    try:
        rec = campaign_run.run_one(campaign_run._job(plan, plan.runs[0],
                                                     campaign_run.CampaignOptions(tmp_path / "out")))
    finally:
        worker.close()
    assert worker.killed == 1 and worker.crashes == 1
    assert rec["error"] is None and rec["worker_restarts"] == 1, rec
    fresh, _ = _fly(tmp_path, "fresh", SECOND)
    assert rec["iae"] == fresh["iae"] and rec["max_abs_error"] == fresh["max_abs_error"]
