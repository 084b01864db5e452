"""Campaign files, their runs and statistics; resume after an interruption, Dask, UDP side by side."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from ground.campaign import apply_params, cell_stats, load_campaign, verdict
from ground.campaign_run import CampaignOptions, load_records, run_campaign
from ground.scenario import load_scenario
from mqshared.metrics import wilson_interval
from mqshared.strict_yaml import ConfigError
from short_scenario import short_scenario

SHORT = short_scenario("short_camp", hold_s=0.5, duration_s=2.5, run_s=3.0,
                       faults=((1.5, 4, 0.3), (2.0, 1, 0.2)))
GRID = """
name: tiny
scenarios: [short.yaml]
grid:
  seed: [1, 2]
  loss_scale: [1.0, 4.0]
  fault_time_s: [1.0, 2.0]
success: {no_crash: true, max_error: {x: 0.4}}
"""


def write(tmp_path, campaign=GRID, scenario=SHORT):
    (tmp_path / "short.yaml").write_text(scenario)
    path = tmp_path / "c.yaml"
    path.write_text(campaign)
    return path


def test_grid_is_the_product_with_stable_ids_and_cells_without_seed(tmp_path):
    plan = load_campaign(write(tmp_path))
    assert len(plan.runs) == 8 and len({r["run_id"] for r in plan.runs}) == 8
    assert [r["run_id"] for r in load_campaign(tmp_path / "c.yaml").runs] == [r["run_id"] for r in plan.runs]
    assert len({r["cell"] for r in plan.runs}) == 4
    assert plan.runs[0]["cell"] == "loss_scale=1.0, fault_time_s=1.0"


def test_params_shift_the_set_and_scale_its_losses_clipped(tmp_path):
    write(tmp_path)
    scn, _ = load_scenario(tmp_path / "short.yaml")
    out = apply_params(scn, {"scenario": "short_camp", "seed": 5, "fault_time_s": 10.0, "loss_scale": 4.0})
    assert [(f.t_s, f.motor, f.loss) for f in out.faults] == [(10.0, 4, 1.0), (10.5, 1, 0.8)]
    assert out.seed == 5
    sets = apply_params(scn, {"faults": [{"t_s": 3.0, "motor": 2, "loss": 0.5}], "controller": "pid"})
    assert [(f.t_s, f.motor, f.loss) for f in sets.faults] == [(3.0, 2, 0.5)] and sets.controller == "pid"


@pytest.mark.parametrize("text, needle", [
    (GRID + "extra: 1\n", "extra: unknown key"),
    (GRID.replace("  seed: [1, 2]", "  seeds: [1, 2]"), "grid.seeds: unknown key"),
    (GRID + "random: {runs: 3}\n", "exactly one of grid and random"),
    (GRID.replace("fault_time_s: [1.0, 2.0]", "controller: [at2fbc, magic]"), "grid.controller[1]: 'magic'"),
    (GRID + "heatmap: [seed, wind]\n", "heatmap: 'wind' is not one of"),
    (GRID.replace("short.yaml", "missing.yaml"), "missing.yaml"),
])
def test_bad_campaigns_name_file_and_key(tmp_path, text, needle):
    with pytest.raises(ConfigError) as err:
        load_campaign(write(tmp_path, text))
    msg = str(err.value)
    assert needle in msg and ("c.yaml" in msg or "missing.yaml" in msg), msg


def test_random_draws_are_seeded(tmp_path):
    text = ("name: r\nscenarios: [short.yaml]\nrandom:\n  runs: 5\n  seed: 3\n"
            "  loss_scale: {low: 0.5, high: 1.0}\n  controller: [at2fbc, pid]\n")
    a, b = load_campaign(write(tmp_path, text)), load_campaign(write(tmp_path, text))
    assert [r["params"] for r in a.runs] == [r["params"] for r in b.runs]
    assert all(0.5 <= r["params"]["loss_scale"] <= 1.0 for r in a.runs)
    assert len({r["params"]["seed"] for r in a.runs}) == 5
    assert {r["cell"] for r in a.runs} <= {"controller=at2fbc", "controller=pid"}
    other = load_campaign(write(tmp_path, text.replace("seed: 3", "seed: 4")))
    assert [r["params"] for r in other.runs] != [r["params"] for r in a.runs]


def test_wilson_interval_and_cell_statistics():
    assert wilson_interval(0, 0) == (None, None)
    low, high = wilson_interval(5, 10)
    assert low == pytest.approx(0.2366, abs=1e-4) and high == pytest.approx(0.7634, abs=1e-4)
    axes = ("x", "y", "z", "phi", "theta", "psi")
    recs = [{"passed": k < 3, "crashed": k == 3, "failure": None if k < 3 else "crash: tilt", "error": None,
             "iae": {a: float(k) for a in axes}, "max_abs_error": {a: float(k) for a in axes}} for k in range(4)]
    recs.append({"passed": False, "failure": "error: boom", "error": "boom"})
    s = cell_stats(recs)
    assert (s["n"], s["successes"], s["errors"], s["crashes"]) == (4, 3, 1, 1)
    assert s["iae_median_x"] == 1.5 and s["iae_p95_y"] == pytest.approx(2.85)
    assert s["top_failure"] in ("crash: tilt (1)", "error: boom (1)")


def test_verdict_adds_the_campaign_criteria_to_the_scenario_expectations(tmp_path):
    plan = load_campaign(write(tmp_path))
    report = {"expectations": [{"name": "no_crash", "limit": True, "value": True, "passed": True}],
              "iae": {"x": 1.0}, "max_abs_error": {"x": 0.5}, "crashed": False, "completed": True,
              "crash_reason": ""}
    passed, failure, checks = verdict(plan.campaign, report)
    assert not passed and failure == "success.max_error.x" and len(checks) == 3


def test_success_judges_the_estimate_and_fdi_keys_and_refuses_what_needs_the_log(tmp_path):
    campaign = GRID.replace("success: {no_crash: true, max_error: {x: 0.4}}",
                            "success: {estimate_error_iae_max: {north: 1.0}, fdi_max_error: 0.05}")
    plan = load_campaign(write(tmp_path, campaign))
    report = {"expectations": [], "iae": {"x": 1.0}, "max_abs_error": {"x": 0.5}, "crashed": False,
              "completed": True, "crash_reason": "", "estimate_error_iae": {"north": 1.5},
              "fdi": {"4": {"fault_t_s": 1.5, "beta": 0.3, "beta_hat": 0.28, "detection_delay_s": 0.1,
                            "false_alarms": 0}}}
    passed, failure, checks = verdict(plan.campaign, report)
    names = [c["name"] for c in checks]
    assert not passed and failure == "success.estimate_error_iae_max.north", names
    assert "success.fdi_max_error.motor4" in names and "success.fdi_false_alarms" in names, names
    for key in ("landed_and_disarmed: true", "max_error_from_s: 5.0"):
        with pytest.raises(ConfigError, match=key.split(":")[0]):
            load_campaign(write(tmp_path, GRID.replace("no_crash: true", key)))


def _campaign_cmd(path, out, *extra):
    return [sys.executable, "-m", "ground.scenario_cli", "campaign", str(path), "--out", str(out), *extra]


def _children(pid: int) -> list[int]:
    out = []
    for stat in os.listdir("/proc"):
        if stat.isdigit():
            try:
                fields = open(f"/proc/{stat}/stat").read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid and b"resource_tracker" not in open(f"/proc/{stat}/cmdline", "rb").read():
                out.append(int(stat))
    return out


@pytest.mark.e2e
@pytest.mark.timeout(240)
@pytest.mark.parametrize("how", ["ctrl-c", "killed worker"])
def test_an_interrupted_campaign_loses_nothing_and_resumes_only_what_is_missing(tmp_path, how):
    path = write(tmp_path)
    out = tmp_path / "out"
    runs = out / "runs.jsonl"
    proc = subprocess.Popen(_campaign_cmd(path, out, "--workers", "1"), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not runs.exists() or len(runs.read_text().splitlines()) < 3):
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    if how == "ctrl-c":
        os.killpg(proc.pid, signal.SIGINT)               # Ctrl-C: the whole process group
    else:
        workers = _children(proc.pid)                    # the pool's one worker process
        assert workers
        for pid in workers:
            os.kill(pid, signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == (130 if how == "ctrl-c" else 1), err
    assert (b"the same command runs the rest" if how == "ctrl-c" else b"run the same command again") in err
    before = runs.read_text().splitlines()
    assert 3 <= len(before) < 8
    done = load_records(runs)
    result = subprocess.run(_campaign_cmd(path, out, "--workers", "2"), capture_output=True, text=True,
                            timeout=180)
    assert result.returncode == 0, result.stderr
    assert f"({8 - len(done)} now)" in result.stdout
    after = runs.read_text().splitlines()
    assert after[:len(before)] == before                 # nothing finished was run again or lost
    final = load_records(runs)
    assert len(final) == 8 and all(final[k] == v for k, v in done.items())
    assert (out / "summary.csv").read_text().count("\n") == 5
    md = (out / "summary.md").read_text()
    assert "8 of 8 runs finished" in md
    for rec in final.values():                            # tlogs only for the failed runs
        kept = (out / "runs" / rec["run_id"] / "flight.tlog").exists()
        assert kept == (not rec["passed"]), rec


@pytest.mark.e2e
@pytest.mark.timeout(240)
def test_dask_local_cluster_gives_the_local_engines_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    plan = load_campaign(write(tmp_path, GRID.replace("seed: [1, 2]", "seed: [1]")
                               .replace("fault_time_s: [1.0, 2.0]", "fault_time_s: [1.0]")))
    local = run_campaign(plan, CampaignOptions(tmp_path / "local", workers=2), stream=open(os.devnull, "w"))
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        dask = run_campaign(plan, CampaignOptions(tmp_path / "dask", engine="dask",
                                                  address=cluster.scheduler_address),
                            stream=open(os.devnull, "w"))
    assert local["done"] == dask["done"] == 2

    def flight(rec):
        return {k: rec[k] for k in ("params", "passed", "failure", "iae", "max_abs_error", "crashed", "completed")}
    assert {k: flight(v) for k, v in local["records"].items()} == {k: flight(v) for k, v in dask["records"].items()}


@pytest.mark.e2e
@pytest.mark.timeout(240)
def test_four_udp_pairs_at_once_never_clash(tmp_path):
    plan = load_campaign(write(tmp_path, GRID.replace("fault_time_s: [1.0, 2.0]", "fault_time_s: [1.0]")))
    result = run_campaign(plan, CampaignOptions(tmp_path / "out", workers=4, transport="udp"),
                          stream=open(os.devnull, "w"))
    errors = [r["error"] for r in result["records"].values() if r["error"]]
    assert result["done"] == 4 and not errors, errors


@pytest.mark.e2e
@pytest.mark.timeout(240)
def test_table_is_a_campaign_over_controllers(tmp_path, capsys):
    from ground.scenario_cli import main
    write(tmp_path)
    out = tmp_path / "table"
    assert main(["table", str(tmp_path / "short.yaml"), "--controllers", "at2fbc,pid", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "| State | at2fbc (ours) | pid (ours) | bound |" in text      # no Table 3 values: no paper column
    rows = json.loads((out / "table.json").read_text())
    assert [r["controller"] for r in rows] == ["at2fbc", "pid"] and all(r["iae"]["x"] > 0 for r in rows)
    assert len(load_records(out / "runs.jsonl")) == 2


class _Stream:
    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


@pytest.mark.parametrize("tty", [False, True])
def test_progress_is_one_line_per_update_unless_a_terminal(tty):
    from ground.campaign_run import Progress
    stream = _Stream(tty)
    p = Progress("c", total=4, done=1, failed=0, stream=stream)
    p.update()
    p.update({"passed": False})
    p.close()
    lines = [line for line in stream.text.split("\n") if line]
    assert "campaign c: 2/4 done, 1 failed" in stream.text and "ETA" in stream.text
    assert len(lines) == (1 if tty else 2) and (stream.text.count("\r") == (2 if tty else 0))
