"""Benchmark (not a test): the in-process transport and campaign throughput, side by side in one run.

1. The same scenario (configs/scenarios/task1_rigid_ekf.yaml, 43 s of sim time) flown with
   ``--transport udp`` and ``--transport inprocess``, interleaved ``--repeats`` times: the
   real-time factor of each (the sim's own, lockstep only), the whole command's wall time and
   the CPU seconds of its programs (getrusage of the children: the UDP pair busy-polls in both
   programs, the in-process one computes in one), and whether the reports agree (timings aside);
   and the issue's 30 s Task 1 scenario (33 s of sim time) in-process, the whole command (goal 4 s).
2. A ``--runs``-run Task 1 campaign (AT2FBC over seeds 1..N, in-process, the issue's 33 s of
   sim time per run: bench/pair.py's 30 s window scenario) with ``--workers 1`` and then
   ``--workers 2``, each flown twice side by side: ``before``, a fresh ``python -m
   mqharness.run`` per run (CampaignOptions.reuse_harness=False, the earlier code path), and
   ``after``, one long-lived harness worker per slot (mqharness/worker.py, the default):
   wall times, ``efficiency=`` wall(2) / wall(1) (goal <= 0.6 on 2 cores), the same results
   every way, and runs per core-minute (start-up included, from the 2-worker run: runs /
   (wall minutes x 2 cores); goal >= 20). ``--no-before`` skips the earlier code path.
3. The same campaign over ``--transport udp`` at that transport's default worker count (one
   pair per two cores: both its programs busy-poll), and ``campaign_rtf_ratio=``, the
   campaign's sim seconds per wall second in-process (``--workers 2``) over UDP's: the real-time
   factor of the whole campaign, start-up included, each transport as a user gets it.
Each campaign is the whole command's wall time (a Python process that imports the ground,
runs the campaign and writes its summary). The machine is shared: the load average is
printed before and after. Figures are printed last, after/before.

    python bench/campaign.py [--repeats 2] [--runs 40] [--no-before]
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
sys.path.insert(0, str(ROOT / "bench"))
from pair import thirty_s_scenario  # noqa: E402  (bench/ is not a package)
from ground.campaign_run import default_workers  # noqa: E402

SCENARIO = ROOT / "configs" / "scenarios" / "task1_rigid_ekf.yaml"
TIMINGS = {"rtf", "flight_wall_s", "wall_s"}
# The campaign through the Python API, so that the earlier code path (a program per run) can be chosen.
CAMPAIGN = """
import sys
from pathlib import Path
from ground.campaign import load_campaign
from ground.campaign_run import CampaignOptions, run_campaign
spec, out, workers, reuse, transport = sys.argv[1:]
result = run_campaign(load_campaign(spec), CampaignOptions(Path(out), workers=int(workers),
                                                           reuse_harness=reuse == "1", transport=transport))
sys.exit(0 if result["done"] == result["total"] else 1)
"""


def _children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def fly(transport: str, out: Path, scenario: Path = SCENARIO) -> dict:
    cpu0, t0 = _children_cpu_s(), time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "ground.scenario_cli", "run", str(scenario), "--out", str(out),
                           "--transport", transport, "--no-figures"], capture_output=True, text=True, timeout=600)
    wall, cpu = time.monotonic() - t0, _children_cpu_s() - cpu0
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{transport} run failed: {proc.stderr.strip()}")
    report = json.loads((out / "report.json").read_text())
    return {"rtf": report["rtf"], "wall": wall, "cpu": cpu,
            "report": {k: v for k, v in report.items() if k not in TIMINGS}}


def campaign(path: Path, out: Path, workers: int, reuse: bool,
             transport: str = "inprocess") -> tuple[float, dict, float, list[float]]:
    """(wall s, {run_id: results}, CPU s of the command and every program it started, each run's rtf)."""
    cpu0, t0 = _children_cpu_s(), time.monotonic()
    proc = subprocess.run([sys.executable, "-c", CAMPAIGN, str(path), str(out), str(workers), str(int(reuse)),
                           transport],
                          capture_output=True, text=True, timeout=3600, cwd=ROOT)
    wall, cpu = time.monotonic() - t0, _children_cpu_s() - cpu0
    if proc.returncode != 0:
        raise SystemExit(f"campaign --workers {workers} failed: {proc.stderr.strip()[-500:]}")
    records, rtfs = {}, []
    for line in (out / "runs.jsonl").read_text().splitlines():
        rec = json.loads(line)
        records[rec["run_id"]] = (rec["passed"], rec["iae"], rec["max_abs_error"])
        rtfs.append(rec["rtf"])
    return wall, records, cpu, rtfs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--no-before", action="store_true", help="skip the earlier code path (a program per run)")
    args = ap.parse_args()
    load0 = os.getloadavg()
    tmp = Path(tempfile.mkdtemp(prefix="bench_campaign_"))
    flights = {"udp": [], "inprocess": []}
    thirty_s, short = thirty_s_scenario(tmp), []
    for k in range(args.repeats):
        for transport in ("udp", "inprocess"):
            flights[transport].append(fly(transport, tmp / f"{transport}{k}"))
        short.append(fly("inprocess", tmp / f"short{k}", thirty_s)["wall"])
    same_report = all(f["report"] == flights["udp"][0]["report"] for t in flights for f in flights[t])
    spec = tmp / "task1_seeds.yaml"
    spec.write_text(f"name: bench_task1_seeds\nscenarios: [{thirty_s}]\n"
                    f"grid: {{seed: [{', '.join(str(s) for s in range(1, args.runs + 1))}]}}\n"
                    "scenario_expectations: false\n")
    ways = ("after",) if args.no_before else ("before", "after")
    camp = {}                           # (way, workers) -> campaign(...); interleaved
    for workers in (1, 2):
        for way in ways:
            camp[way, workers] = campaign(spec, tmp / f"{way}{workers}", workers, way == "after")
    udp_workers = default_workers("udp")
    camp["udp", udp_workers] = campaign(spec, tmp / "udp_campaign", udp_workers, False, "udp")
    load1 = os.getloadavg()
    same_runs = all(c[1] == camp["after", 1][1] for c in camp.values())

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
    print("the 30 s Task 1 scenario (33 s sim), in-process, the whole command (start-up and report, no "
          "figures): " + ", ".join(f"{w:.2f}" for w in short) + " s (goal 4 s)")
    for way in ways:
        (w1, _, c1, _), (w2, _, c2, _) = camp[way, 1], camp[way, 2]
        print(f"campaign of {args.runs} Task 1 runs (33 s sim each), {way:6s}: --workers 1 {w1:.1f} s, "
              f"--workers 2 {w2:.1f} s wall; CPU {c1 / args.runs:.2f}, {c2 / args.runs:.2f} s per run "
              f"({60.0 * args.runs / c2:.1f} runs per CPU-minute with 2 workers: the rate the cores "
              "would give if they were ours alone)")
    wu, _, cu, rtf_cu = camp["udp", udp_workers]
    wi, _, _, rtf_ci = camp["after", 2]
    print(f"the same campaign over UDP, --workers {udp_workers} (its default): {wu:.1f} s wall, CPU "
          f"{cu / args.runs:.2f} s per run, each run's rtf median {med(rtf_cu):.1f} (in-process --workers 2: "
          f"{med(rtf_ci):.1f})")
    print(f"identical results run for run, every campaign (UDP included): {same_runs}")
    print(f"campaign_rtf_ratio={wu / wi:.2f} (sim seconds per wall second of the whole campaign, start-up "
          f"included, in-process --workers 2 / UDP --workers {udp_workers}, each transport's default)")
    print(f"inprocess_rtf_ratio={rtf_i / rtf_u:.2f} (udp {rtf_u:.1f}, inprocess {rtf_i:.1f}; goal >= 2)")
    print(f"busy_poll_cpu_ratio={med([f['cpu'] for f in flights['udp']]) / med([f['cpu'] for f in flights['inprocess']]):.2f} "
          "(UDP pair's CPU seconds / in-process, same flight)")

    def rate(way):
        return args.runs / (camp[way, 2][0] / 60.0) / 2

    def eff(way):
        return camp[way, 2][0] / camp[way, 1][0]
    before = ("" if args.no_before else f"; before {rate('before'):.1f}")
    print(f"runs_per_core_minute={rate('after'):.1f} (goal >= 20{before})")
    before = ("" if args.no_before else f"; before {eff('before'):.2f}")
    print(f"efficiency={eff('after'):.2f} (goal <= 0.6{before})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
