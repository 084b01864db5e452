"""Run a campaign: its runs on a local process pool or a Dask cluster, resumable (mq-scenario campaign).

Owns, into ``--out DIR``:
- DIR/runs.jsonl, one line per finished run (run_id, cell, params, verdict, report
  fields, wall time), appended and flushed by this process only, as each run ends:
  an interrupted campaign (Ctrl-C, a killed worker, a full disk) loses nothing
  finished, and the same command runs only the runs missing from it (a torn last
  line, or a run that ended in an error rather than a flight, is run again);
- DIR/runs/<run_id>/ of each run (its tlog and program logs), deleted when the run
  succeeded unless ``keep_logs``;
- DIR/summary.csv and DIR/summary.md (ground/campaign.py's statistics per cell), and
  with matplotlib the figures DIR/success_heatmap.png and DIR/iae_distributions.png;
- the progress line (done/total, failures, rate, ETA) on stderr: rewritten in place
  on a terminal, one line per update otherwise.
Engines: ``local`` (concurrent.futures process pool, ``workers`` = default_workers() by
default) and ``dask`` (distributed.Client on ``address``, or a LocalCluster of
``workers`` processes when none is given); both call the same run_one.
Each run is one mq-scenario run (ground/scenario_run.py) with its own ports (bound on
0 and learnt), so runs side by side never clash; in-process transport by default:
each worker slot keeps one long-lived harness program (ground/campaign_worker.py) that
flies its runs one after another in one process (no busy-polling pair, no start-up per run).
"""
from __future__ import annotations

import atexit
import csv
import json
import multiprocessing.util
import os
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ground.campaign_worker import HarnessWorker
from ground.campaign import GRID_AXES, Plan, apply_params, cell_label, summarize, verdict
from ground.errors import GroundError
from ground.scenario import load_scenario
from ground.scenario_run import RunOptions, run_scenario
from mqshared.names import AXES, UNITS
from mqshared.strict_yaml import ConfigError

RUNS_FILE = "runs.jsonl"
ENGINES = ("local", "dask")


@dataclass(frozen=True)
class CampaignOptions:
    out_dir: Path
    workers: int | None = None          # None: the core count
    engine: str = "local"
    address: str | None = None          # dask scheduler, e.g. tcp://10.0.0.1:8786
    transport: str = "inprocess"
    keep_logs: bool = False
    windows: tuple[tuple[float, float], ...] = ()   # extra IAE windows (ground/scenario_run.py)
    reuse_harness: bool = True          # inprocess: a long-lived worker per slot (False: a program per run)


def default_workers(transport: str) -> int:
    """One run per core in process; a UDP pair busy-polls in BOTH programs (sim/link/hil.py,
    autopilot/app.py SPIN_S), so one UDP pair per two cores: never two pollers on a core."""
    cores = os.cpu_count() or 1
    return cores if transport == "inprocess" else max(1, cores // 2)


# ---- one run (in a worker) ----------------------------------------------------------------------

_WORKER: tuple[int, HarnessWorker] | None = None   # (pid, this process's long-lived harness)
_RETRIES = 1                                # a run whose worker died is flown again this often


def _worker() -> HarnessWorker:
    global _WORKER
    if _WORKER is None or _WORKER[0] != os.getpid():     # a forked child never shares its parent's
        worker = HarnessWorker()
        # End it with this process (a pool's or a Dask worker), not only at the end of its input.
        multiprocessing.util.Finalize(worker, worker.close, exitpriority=10)
        atexit.register(worker.close)
        _WORKER = (os.getpid(), worker)
    return _WORKER[1]


def run_one(job: dict) -> dict:
    """Fly one run of a campaign and return its runs.jsonl record (never raises for a failed run).
    In-process runs are flown by this process's long-lived harness worker (ground/campaign_worker.py);
    a run during which it died is flown again by a new one (``worker_restarts`` counts them)."""
    t0 = time.monotonic()
    out = Path(job["out_dir"]) / "runs" / job["run_id"]
    rec = {"run_id": job["run_id"], "cell": job["cell"], "params": job["params"], "error": None}
    worker = _worker() if job["transport"] == "inprocess" and job["reuse_harness"] else None
    restarts = 0
    while True:
        crashes = worker.crashes if worker else 0
        try:
            base, items = load_scenario(job["scenario_file"])
            scn = apply_params(base, job["params"], Path(job["base_dir"]))
            report = run_scenario(scn, items, RunOptions(out, figures=False, transport=job["transport"],
                                                         windows=tuple(map(tuple, job.get("windows", ()))),
                                                         harness=worker.launch if worker else None))
            break
        except (GroundError, ValueError, ConfigError, OSError) as exc:
            if worker and worker.crashes > crashes and restarts < _RETRIES:
                restarts += 1
                continue
            rec.update(passed=False, failure=f"error: {exc}", error=str(exc), worker_restarts=restarts,
                       wall_s=round(time.monotonic() - t0, 3), log_dir=str(out))
            return rec
    rec["worker_restarts"] = restarts
    passed, failure, checks = verdict(job["campaign"], report)
    keep = job["keep_logs"] or not passed
    if not keep:
        shutil.rmtree(out, ignore_errors=True)
    rec.update(passed=passed, failure=failure, checks=checks,
               **{k: report[k] for k in ("iae", "max_abs_error", "tilt_iae_bound", "estimate_error_iae", "windows",
                                         "crashed", "crash_reason", "completed", "faults", "plant_changes", "rtf",
                                         "flight_wall_s")},
               wall_s=round(time.monotonic() - t0, 3), log_dir=str(out) if keep else None)
    return rec


# ---- the campaign ------------------------------------------------------------------------------

def load_records(path: Path) -> dict:
    """The finished runs in runs.jsonl by run_id (a torn last line is skipped; the last record wins)."""
    records = {}
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                rec = json.loads(line)
            except ValueError:
                continue
            if isinstance(rec, dict) and "run_id" in rec:
                records[rec["run_id"]] = rec
    return records


class Progress:
    def __init__(self, name: str, total: int, done: int, failed: int, stream=None):
        self.name, self.total, self.done, self.failed = name, total, done, failed
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.t0 = time.monotonic()
        self.new = 0

    def update(self, rec: dict | None = None) -> None:
        if rec is not None:
            self.done += 1
            self.new += 1
            self.failed += not rec["passed"]
        elapsed = time.monotonic() - self.t0
        rate = self.new / elapsed * 60.0 if elapsed > 0 and self.new else 0.0
        left = self.total - self.done
        eta = f"{left / rate:.1f} min" if rate > 0 else "-"
        line = (f"campaign {self.name}: {self.done}/{self.total} done, {self.failed} failed, "
                f"{rate:.1f} runs/min, ETA {eta}")
        if self.tty:
            self.stream.write("\r" + line + "\x1b[K")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def run_campaign(plan: Plan, opts: CampaignOptions, stream=None) -> dict:
    """Run every run of ``plan`` not yet in DIR/runs.jsonl, then write the summary and figures.
    Returns {"total", "done", "ran", "failed", "records"}; KeyboardInterrupt propagates after the
    finished runs are safe (the summary is still written for them)."""
    out = Path(opts.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / RUNS_FILE
    records = load_records(path)
    wanted = {r["run_id"] for r in plan.runs}
    done = {k: v for k, v in records.items() if k in wanted and v.get("error") is None}
    todo = [r for r in plan.runs if r["run_id"] not in done]
    jobs = [_job(plan, r, opts) for r in todo]
    progress = Progress(plan.campaign.name, len(plan.runs), len(done),
                        sum(not r["passed"] for r in done.values()), stream)
    progress.update()
    ran = 0
    try:
        with open(path, "a") as sink:
            def finished(rec: dict) -> None:
                nonlocal ran
                sink.write(json.dumps(rec) + "\n")
                sink.flush()
                os.fsync(sink.fileno())
                records[rec["run_id"]] = rec
                ran += 1
                progress.update(rec)
            if jobs:
                _execute(jobs, opts, finished)
    finally:
        progress.close()
        write_summary(plan, records, out)
    final = {k: records[k] for k in wanted if k in records}
    return {"total": len(plan.runs), "done": sum(r.get("error") is None for r in final.values()), "ran": ran,
            "failed": sum(not r["passed"] for r in final.values()), "records": final}


def _job(plan: Plan, run: dict, opts: CampaignOptions) -> dict:
    scn, _ = plan.scenarios[run["params"]["scenario"]]
    return {**run, "scenario_file": scn.source, "campaign": plan.campaign, "base_dir": str(plan.base_dir),
            "out_dir": str(opts.out_dir),
            "transport": opts.transport, "keep_logs": opts.keep_logs, "windows": [list(w) for w in opts.windows],
            "reuse_harness": opts.reuse_harness}


def _execute(jobs: list[dict], opts: CampaignOptions, finished) -> None:
    if opts.engine == "dask":
        _execute_dask(jobs, opts, finished)
        return
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    workers = opts.workers or default_workers(opts.transport)
    pool = ProcessPoolExecutor(max_workers=min(workers, len(jobs)))
    try:
        futures = [pool.submit(run_one, job) for job in jobs]
        for fut in as_completed(futures):
            finished(fut.result())
    except BrokenProcessPool:
        raise GroundError("a campaign worker died (killed?); the finished runs are kept: "
                          "run the same command again to run the rest") from None
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _execute_dask(jobs: list[dict], opts: CampaignOptions, finished) -> None:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ValueError("--engine dask needs Dask's distributed package: pip install -e '.[cluster]'") from None
    cluster = None
    if opts.address is None:
        cluster = LocalCluster(n_workers=opts.workers or default_workers(opts.transport), threads_per_worker=1,
                               processes=True, dashboard_address=None)
    try:
        with Client(opts.address or cluster, timeout="20s") as client:
            futures = client.map(run_one, jobs, key=[f"run-{j['run_id']}" for j in jobs], pure=False)
            for fut in as_completed(futures):
                finished(fut.result())
    except OSError as exc:
        raise GroundError(f"cannot reach the Dask scheduler at {opts.address}: {exc}") from None
    finally:
        if cluster is not None:
            cluster.close()


# ---- outputs -------------------------------------------------------------------------------------

def _fmt(v, digits: int = 3) -> str:
    return "-" if v is None else f"{v:.{digits}g}"


def write_summary(plan: Plan, records: dict, out: Path) -> list[Path]:
    """summary.csv, summary.md and (with matplotlib) the figures, from the runs finished."""
    rows = summarize(plan, records)
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (out / "summary.md").write_text(summary_markdown(plan, rows, records))
    return write_figures(plan, records, out)


def summary_markdown(plan: Plan, rows: list[dict], records: dict) -> str:
    c = plan.campaign
    finished = sum(1 for r in plan.runs if r["run_id"] in records)
    total_ok = sum(r["successes"] for r in rows)
    total_n = sum(r["n"] for r in rows)
    lines = [f"# Campaign {c.name}", "", *([c.description, ""] if c.description else []),
             f"{finished} of {len(plan.runs)} runs finished; {total_ok} of {total_n} succeeded. "
             f"Success: {_success_text(c)}. Cells vary {', '.join(a for a in plan.axes if a not in ('seed', 'draw')) or 'nothing'}; "
             f"IAE per axis as median / p95 ({', '.join(f'{a} {UNITS[a]}' for a in AXES)}).", "",
             "| cell | N | success [95 % CI] | " + " | ".join(f"IAE {a}" for a in AXES)
             + " | p95 max xy err (m) | crashes | most common failure |",
             "|---|---:|---|" + "---:|" * len(AXES) + "---:|---:|---|"]
    for r in rows:
        rate = "-" if r["n"] == 0 else (f"{r['success_rate']:.0%} [{r['wilson_low']:.0%}, {r['wilson_high']:.0%}]")
        iae = " | ".join(f"{_fmt(r[f'iae_median_{a}'])} / {_fmt(r[f'iae_p95_{a}'])}" for a in AXES)
        errors = f" (+{r['errors']} errors)" if r["errors"] else ""
        lines.append(f"| {r['cell']} | {r['n']}{errors} | {rate} | {iae} | {_fmt(r['max_err_xy_p95_m'])} | "
                     f"{r['crashes']} | {r['top_failure'] or '-'} |")
    return "\n".join(lines) + "\n"


def _success_text(c) -> str:
    s = c.success
    parts = ["no crash"] if s.no_crash else []
    parts += ["mission completed"] if s.mission_completed else []
    for label, limits, op in (("max error", s.max_error, "<="), ("IAE", s.iae_max, "<="),
                              ("IAE", s.iae_min, ">="), ("max error", s.max_error_min, ">=")):
        parts += [f"{label} {a} {op} {getattr(limits, a):g}" for a in AXES if getattr(limits, a) is not None]
    if c.scenario_expectations:
        parts.append("the scenario's own expectations")
    return ", ".join(parts) or "nothing (every run succeeds)"


def heatmap_axes(plan: Plan) -> tuple[str, str] | None:
    if plan.campaign.heatmap is not None:
        return plan.campaign.heatmap
    varying = [a for a in plan.axes if a in GRID_AXES and a != "seed"]
    return (varying[0], varying[1]) if len(varying) >= 2 else None


def _axis_value(params: dict, axis: str):
    v = params.get(axis)
    return cell_label(params, [axis]).split("=", 1)[1] if axis in ("faults", "plant_changes") else v


def _heat_panel(ax, recs, xs, ys, ax_x: str, ax_y: str, label_y: bool = True):
    """One success-rate map of ``recs`` over (xs, ys), k/n written in each cell."""
    import numpy as np
    ok = np.zeros((len(ys), len(xs)))
    n = np.zeros((len(ys), len(xs)))
    for rec in recs:
        i = _index(ys, _axis_value(rec["params"], ax_y))
        j = _index(xs, _axis_value(rec["params"], ax_x))
        n[i, j] += 1
        ok[i, j] += rec["passed"]
    rate = np.where(n > 0, ok / np.maximum(n, 1), np.nan)
    im = ax.imshow(rate, vmin=0.0, vmax=1.0, cmap="RdYlGn", origin="lower", aspect="auto")
    for i in range(len(ys)):
        for j in range(len(xs)):
            if n[i, j]:
                ax.text(j, i, f"{ok[i, j]:.0f}/{n[i, j]:.0f}", ha="center", va="center", fontsize=8)
    ax.set_xticks(range(len(xs)), [_tick(v) for v in xs], rotation=30, ha="right", fontsize=8)
    ax.set_yticks(range(len(ys)), [_tick(v) for v in ys] if label_y else [], fontsize=8)
    ax.set_xlabel(ax_x)
    if label_y:
        ax.set_ylabel(ax_y)
    return im


def write_figures(plan: Plan, records: dict, out: Path) -> list[Path]:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    import numpy as np

    flown = [records[r["run_id"]] for r in plan.runs if r["run_id"] in records
             and records[r["run_id"]].get("error") is None]
    written = []
    axes = heatmap_axes(plan)
    if axes is not None and flown:
        ax_x, ax_y = axes
        xs = _ordered(plan, ax_x)
        ys = _ordered(plan, ax_y)
        if all(isinstance(v, float) for v in xs + ys) and plan.campaign.random is not None:
            xs, ys = _bins(xs), _bins(ys)
        # One panel per controller when the controller varies and is not a map axis.
        split = "controller" in plan.axes and "controller" not in axes
        panels = _ordered(plan, "controller") if split else [None]
        fig, grid = plt.subplots(1, len(panels), squeeze=False,
                                 figsize=(1.0 * len(xs) * len(panels) + 4.0, 0.6 * len(ys) + 2.5))
        for k, (ax, panel) in enumerate(zip(grid[0], panels)):
            recs = [r for r in flown if panel is None or r["params"].get("controller") == panel]
            im = _heat_panel(ax, recs, xs, ys, ax_x, ax_y, label_y=k == 0)
            ax.set_title(f"{panel} ({len(recs)} runs)" if split else
                         f"{plan.campaign.name}: success rate ({len(recs)} runs)", fontsize=9)
        if split:
            fig.suptitle(f"{plan.campaign.name}: success rate", fontsize=10)
        fig.colorbar(im, ax=list(grid[0]), label="success rate")
        written.append(out / "success_heatmap.png")
        fig.savefig(written[-1], dpi=110, bbox_inches="tight")
        plt.close(fig)
    if flown:
        fig, grid = plt.subplots(2, 3, figsize=(11, 6))
        for ax, a in zip(grid.flat, AXES):
            good = [r["iae"][a] for r in flown if r["passed"]]
            bad = [r["iae"][a] for r in flown if not r["passed"]]
            values = good + bad
            bins = 20
            if min(values) > 0.0 and max(values) > 20.0 * min(values):     # heavy tails: log bins
                bins = np.geomspace(min(values), max(values), 21)
                ax.set_xscale("log")
            ax.hist([good, bad], bins=bins, stacked=True, color=["tab:green", "tab:red"],
                    label=[f"succeeded ({len(good)})", f"failed ({len(bad)})"])
            ax.set_title(f"IAE {a} ({UNITS[a]})", fontsize=9)
            ax.set_ylabel("runs", fontsize=8)
        grid.flat[0].legend(fontsize=7)
        fig.suptitle(f"{plan.campaign.name}: IAE distributions over {len(flown)} runs")
        fig.tight_layout()
        written.append(out / "iae_distributions.png")
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)
    return written


def _ordered(plan: Plan, axis: str) -> list:
    seen = []
    for r in plan.runs:
        v = _axis_value(r["params"], axis)
        if v not in seen:
            seen.append(v)
    return sorted(seen) if all(isinstance(v, (int, float)) for v in seen) else seen


def _bins(values: list, n: int = 5) -> list[tuple[float, float]]:
    lo, hi = min(values), max(values)
    step = (hi - lo) / n or 1.0
    return [(lo + k * step, lo + (k + 1) * step) for k in range(n)]


def _index(levels: list, value) -> int:
    if levels and isinstance(levels[0], tuple):
        return next((k for k, (lo, hi) in enumerate(levels) if value < hi), len(levels) - 1)
    return levels.index(value)


def _tick(v) -> str:
    if isinstance(v, tuple):
        return f"{v[0]:.3g}-{v[1]:.3g}"
    return f"{v:g}" if isinstance(v, float) else str(v)
