"""Benchmark (not a test): AT2FBC on the paper's Task 1 over noise seeds, as a campaign.

A thin wrapper over ``mq-scenario campaign``: the runs are those of
configs/scenarios/task1_<model>_<estimator>.yaml over the seeds (the campaign
engine, in-process transport, every core), with the paper's Task 1 faults or none,
Task 3's plant change, and AT2FBC gains from a file and/or single-field overrides
(written to a gains file in the output directory, the scenario key ``gains``).
IAE over the 30 s from the mission start, as every report computes it
(ground/report.py with mqshared/metrics.py, from the tlog).

    python bench/task1_seeds.py [--seeds 1,2,3,4,5] [--estimator ekf|complementary|truth] [--model rigid|paper]
        [--faults task1|none] [--plant-change none|task3] [--gains FILE] [--set NAME=VALUE ...]
        [--workers N] [--out DIR]

LAST line: ``task1_worst_y_iae=<max over seeds>``.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
from pathlib import Path

import yaml

from autopilot.settings import load_gains
from ground.campaign import Campaign, Grid, plan_campaign
from ground.campaign_run import CampaignOptions, run_campaign
from ground.scenario import Expectations, FaultEvent, PlantChange
from mqshared.names import AXES, TASK1_FAULTS

ROOT = Path(__file__).resolve().parents[1]
TASK3_CHANGES = ((10.0, 1.2, 1.2), (20.0, 1.0, 1.0))                   # task3_rigid_truth.yaml


def _parse_value(text: str):
    try:
        v = float(text)
    except ValueError:
        raise ValueError(f"--set: {text!r} is not a number") from None
    return int(v) if v.is_integer() and "." not in text and "e" not in text.lower() else v


def gains_file(base: str | None, overrides: dict, out: Path) -> str | None:
    """A gains file for the runs: ``base`` with ``overrides`` applied (None: the default file)."""
    if not overrides:
        return None if base is None else str(Path(base).resolve())
    gains = dataclasses.replace(load_gains("at2fbc", base), **overrides)
    path = out / "at2fbc_gains.yaml"
    path.write_text(yaml.safe_dump(dataclasses.asdict(gains), sort_keys=False))
    return str(path)


def table(records: list[dict]) -> str:
    head = "| seed | " + " | ".join(AXES) + " | max |x| | max |y| | result |"
    lines = [head, "|---" * (len(AXES) + 4) + "|"]
    for r in records:
        state = "ERROR" if r["error"] else "CRASHED" if r["crashed"] else \
            ("completed" if r["completed"] else "not completed")
        vals = " | ".join(f"{r['iae'][a]:.3f}" for a in AXES) if not r["error"] else " | ".join("-" * len(AXES))
        lines.append(f"| {r['params']['seed']} | {vals} | {r['max_abs_error']['x']:.2f} | "
                     f"{r['max_abs_error']['y']:.2f} | {state} |" if not r["error"] else
                     f"| {r['params']['seed']} | {vals} | - | - | {state}: {r['error']} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1,2,3,4,5")
    ap.add_argument("--estimator", choices=("ekf", "complementary", "truth"), default="ekf")
    ap.add_argument("--faults", choices=("task1", "none"), default="task1")
    ap.add_argument("--plant-change", choices=("none", "task3"), default="none")
    ap.add_argument("--model", choices=("rigid", "paper"), default="rigid")
    ap.add_argument("--gains", help="AT2FBC gains file (default configs/controllers/at2fbc.yaml)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override one AT2FBC gain field (repeatable)")
    ap.add_argument("--workers", type=int, default=None, help="parallel runs (default: the core count)")
    ap.add_argument("--out", help="campaign directory (default: a new temporary one)")
    args = ap.parse_args(argv)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="task1_seeds_"))
    out.mkdir(parents=True, exist_ok=True)
    try:
        seeds = tuple(int(s) for s in args.seeds.split(",") if s)
        overrides = dict((k, _parse_value(v)) for k, _, v in (s.partition("=") for s in args.set))
        fields = {f.name for f in dataclasses.fields(load_gains("at2fbc", args.gains))}
        unknown = [k for k in overrides if k not in fields]
        if unknown:
            raise ValueError(f"--set: unknown AT2FBC gain {unknown[0]!r}")
        gains = gains_file(args.gains, overrides, out)
    except ValueError as exc:
        print(f"task1_seeds: {exc}", file=sys.stderr)
        return 2
    faults = tuple(FaultEvent(t, m, b) for t, m, b in TASK1_FAULTS) if args.faults == "task1" else ()
    changes = tuple(PlantChange(t, ms, js) for t, ms, js in TASK3_CHANGES) if args.plant_change == "task3" else ()
    scenario = ROOT / "configs" / "scenarios" / f"task1_{args.model}_{args.estimator}.yaml"
    campaign = Campaign(name="task1_seeds", scenarios=(str(scenario),),
                        grid=Grid(seed=seeds, controller=("at2fbc",), gains=(gains,) if gains else (),
                                  faults=(faults,), plant_changes=(changes,)),
                        success=Expectations(no_crash=True, mission_completed=True),
                        scenario_expectations=False)
    result = run_campaign(plan_campaign(campaign, ROOT), CampaignOptions(out, args.workers),
                          stream=open(os.devnull, "w"))
    records = sorted(result["records"].values(), key=lambda r: r["params"]["seed"])
    print(f"AT2FBC, Task 1 path, faults {args.faults}, plant change {args.plant_change}, "
          f"{args.model} plant, {args.estimator}; IAE over 30 s from the mission start"
          + (f"; overrides {overrides}" if overrides else "") + f"; campaign in {out}")
    print(table(records))
    flown = [r for r in records if not r["error"]]
    if not flown:
        print("task1_seeds: no run flew", file=sys.stderr)
        return 1
    worst = {a: max(r["iae"][a] for r in flown) for a in AXES}
    print("worst: " + " ".join(f"{a} {worst[a]:.3f}" for a in AXES))
    print(f"task1_worst_y_iae={worst['y']:.3f}")
    return 0 if len(flown) == len(records) else 1


if __name__ == "__main__":
    sys.exit(main())
