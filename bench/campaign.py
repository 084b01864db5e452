"""Benchmark (not a test): the in-process transport and campaign throughput, side by side in one run.

1. The same scenario (configs/scenarios/task1_rigid_ekf.yaml, 43 s of sim time) flown with
   ``--transport udp`` and ``--transport inprocess``, interleaved ``--repeats`` times: the
   real-time factor of each (the sim's own, lockstep only), the whole command's wall time and
   the CPU seconds of its programs (getrusage of the children: the UDP pair busy-polls in both
   programs, the in-process one computes in one), and whether the reports agree (timings aside).
2. A ``--runs``-run Task 1 campaign (AT2FBC over seeds 1..N, in-process) with ``--workers 1``
   and then ``--workers 2``: wall times, ``efficiency=`` wall(2) / wall(1) (goal <= 0.6 on 2
   cores), the same results either way, and runs per core-minute (start-up included, from the
   2-worker run: runs / (wall minutes x 2 cores); goal >= 20).
The machine is shared: the load average is printed before and after. Figures are printed last.

    python bench/campaign.py [--repeats 2] [--runs 40]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "configs" / "scenarios" / "task1_rigid_ekf.yaml"
TIMINGS = {"rtf", "flight_wall_s", "wall_s"}


def _children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def fly(transport: str, out: Path) -> dict:
    cpu0, t0 = _children_cpu_s(), time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "ground.scenario_cli", "run", str(SCENARIO), "--out", str(out),
                           "--transport", transport, "--no-figures"], capture_output=True, text=True, timeout=600)
    wall, cpu = time.monotonic() - t0, _children_cpu_s() - cpu0
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{transport} run failed: {proc.stderr.strip()}")
    report = json.loads((out / "report.json").read_text())
    return {"rtf": report["rtf"], "wall": wall, "cpu": cpu,
            "report": {k: v for k, v in report.items() if k not in TIMINGS}}


def campaign(path: Path, out: Path, workers: int) -> tuple[float, dict]:
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "ground.scenario_cli", "campaign", str(path), "--out", str(out),
                           "--workers", str(workers)], capture_output=True, text=True, timeout=3600)
    wall = time.monotonic() - t0
    if proc.returncode != 0:
        raise SystemExit(f"campaign --workers {workers} failed: {proc.stderr.strip()[-500:]}")
    records = {}
    for line in (out / "runs.jsonl").read_text().splitlines():
        rec = json.loads(line)
        records[rec["run_id"]] = (rec["passed"], rec["iae"], rec["max_abs_error"])
    return wall, records


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--runs", type=int, default=40)
    args = ap.parse_args()
    load0 = os.getloadavg()
    tmp = Path(tempfile.mkdtemp(prefix="bench_campaign_"))
    flights = {"udp": [], "inprocess": []}
    for k in range(args.repeats):
        for transport in ("udp", "inprocess"):
            flights[transport].append(fly(transport, tmp / f"{transport}{k}"))
    same_report = all(f["report"] == flights["udp"][0]["report"] for t in flights for f in flights[t])
    spec = tmp / "task1_seeds.yaml"
    spec.write_text(f"name: bench_task1_seeds\nscenarios: [{SCENARIO}]\n"
                    f"grid: {{seed: [{', '.join(str(s) for s in range(1, args.runs + 1))}]}}\n"
                    "scenario_expectations: false\n")
    wall1, rec1 = campaign(spec, tmp / "w1", 1)
    wall2, rec2 = campaign(spec, tmp / "w2", 2)
    load1 = os.getloadavg()

    def med(values):
        values = sorted(values)
        return values[len(values) // 2] if len(values) % 2 else 0.5 * (values[len(values) // 2 - 1]
                                                                         + values[len(values) // 2])
    rtf_u, rtf_i = med([f["rtf"] for f in flights["udp"]]), med([f["rtf"] for f in flights["inprocess"]])
    print(f"load average before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, after {load1[0]:.2f} "
          f"{load1[1]:.2f} {load1[2]:.2f} (1, 5, 15 min; {os.cpu_count()} cores, shared)")
    for t in ("udp", "inprocess"):
        print(f"{t:9s}: rtf " + ", ".join(f"{f['rtf']:.1f}" for f in flights[t]) + "; command wall "
              + ", ".join(f"{f['wall']:.2f}" for f in flights[t]) + " s; programs' cpu "
              + ", ".join(f"{f['cpu']:.2f}" for f in flights[t]) + " s")
    print(f"reports identical across transports and repeats (timings aside): {same_report}")
    print(f"campaign of {args.runs} Task 1 runs: --workers 1 {wall1:.1f} s, --workers 2 {wall2:.1f} s; "
          f"identical results: {rec1 == rec2}")
    print(f"inprocess_rtf_ratio={rtf_i / rtf_u:.2f} (udp {rtf_u:.1f}, inprocess {rtf_i:.1f}; goal >= 2)")
    print(f"busy_poll_cpu_ratio={med([f['cpu'] for f in flights['udp']]) / med([f['cpu'] for f in flights['inprocess']]):.2f} "
          "(UDP pair's CPU seconds / in-process, same flight)")
    print(f"runs_per_core_minute={args.runs / (wall2 / 60.0) / 2:.1f} (goal >= 20)")
    print(f"efficiency={wall2 / wall1:.2f} (goal <= 0.6)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
