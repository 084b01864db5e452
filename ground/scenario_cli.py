"""mq-scenario: fly scripted fault-injection scenarios and judge them (console script).

  mq-scenario run FILE|NAME [--out DIR] [--controller NAME] [--estimator NAME] [--speedup X] [--seed N]
                        [--transport udp|inprocess] [--view]
  mq-scenario table FILES|NAMES... [--controllers at2fbc,gfdtsmc,ibsmc,bc,pid] [--out DIR] [--workers N]
                        [--transport inprocess|udp]
  mq-scenario campaign FILE --out DIR [--workers N] [--engine local|dask] [--address ADDR]
                        [--transport inprocess|udp] [--keep-logs]
  mq-scenario list

A scenario is a file path or the name of a bundled one (``mq-scenario list``;
configs/scenarios/ in the checkout, package data in a wheel), from any directory.

``run`` exits 0 when every expectation holds, 1 when one fails (or the run
itself fails), 2 for bad input. ``table`` runs each scenario with each
controller (a campaign over controllers, resumable like one) and prints a
Table-3-style markdown table with the paper's published values beside ours (and writes DIR/table.json and DIR/table.md). ``campaign``
runs a campaign file (configs/campaigns/README.md; ground/campaign_run.py) and
exits 0 when it finished, whatever its success rate; an interrupted one resumes
when the same command is given again.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ground.errors import GroundError
from ground.interrupts import signals_interrupt
from ground.report import parse_window
from ground.scenario import load_scenario
from ground.scenario_run import TRANSPORTS, RunOptions, run_scenario
from ground.view import start_view
from mqshared.names import AXES, CONTROLLERS, ESTIMATE_AXES, UNITS
from mqshared.resources import bundled_scenarios, controller_variants, scenario_path
from mqshared.strict_yaml import ConfigError


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.4g}"


def summary_text(r: dict) -> str:
    lines = [f"## {r['scenario']}: {r['controller']}, {r['estimator']} estimator, {r['model']} model, "
             f"seed {r['seed']}",
             "", f"IAE over sim time {r['window_s'][0]:.3f} .. {r['window_s'][1]:.3f} s (the {r['duration_s']:g} s "
             f"after the mission start at {r['mission_start_s']:.3f} s)", "",
             "| axis | IAE | max abs error |", "|---|---:|---:|"]
    for a in AXES:
        lines.append(f"| {a} | {r['iae'][a]:.4f} {UNITS[a]} | {r['max_abs_error'][a]:.4f} "
                     f"{UNITS[a].split()[0]} |")
    crash = f"CRASHED ({r['crash_reason']})" if r["crashed"] else "no crash"
    lines += ["", f"{crash}; mission {'completed' if r['completed'] else 'not completed'} "
              f"({len(r['items_reached'])} of {r['items']} items reached); real-time factor "
              f"{_fmt(r['rtf'])}; wall {r['wall_s']:.2f} s", ""]
    est = r.get("estimate_error_iae")
    if est is not None:
        lines += ["position estimate error IAE (estimate - truth, m s): "
                  + ", ".join(f"{ax} {est[ax]:.4f}" for ax in ESTIMATE_AXES), ""]
    for w in r.get("windows", ()):
        a, b = w["window"]
        lines.append(f"IAE over {a:g} .. {b:g} s after the mission start: "
                     + ", ".join(f"{ax} {w['iae'][ax]:.4f}" for ax in AXES)
                     + f" (kinematic bound phi >= {w['tilt_iae_bound']['phi']:.4f}, "
                       f"theta >= {w['tilt_iae_bound']['theta']:.4f})")
    if r.get("windows"):
        lines.append("")
    for c in r["expectations"]:
        lines.append(f"  {'PASS' if c['passed'] else 'FAIL'}  {c['name']}: {_fmt_value(c['value'])} "
                     f"(limit {_fmt_value(c['limit'])})")
    lines.append(f"\n{'PASSED' if r['passed'] else 'FAILED'}")
    return "\n".join(lines)


def _fmt_value(v) -> str:
    return str(v) if isinstance(v, bool) else _fmt(v)


def _run(args) -> int:
    scn, items = load_scenario(scenario_path(args.file))
    out = Path(args.out) if args.out else Path("runs") / scn.name
    view = start_view("mq-scenario") if args.view else None      # mq-view's page on this run's vehicle
    try:
        report = run_scenario(scn, items, RunOptions(out, args.controller, args.estimator, args.speedup, args.seed,
                                                     figures=not args.no_figures, transport=args.transport,
                                                     gcs_listen_port=view.vehicle_port if view else None,
                                                     windows=tuple(args.window)))
    finally:
        if view is not None:
            view.close()
    print(summary_text(report))
    print(f"\nreport: {out / 'report.json'}\nlog: {out / 'flight.tlog'}")
    if report.get("figures"):
        print(f"figures: {', '.join(report['figures'])}")
    return 0 if report["passed"] else 1


def table_markdown(rows: list[dict], controllers: list[str], window: tuple[float, float] | None = None) -> str:
    """One block per scenario: axes down, (ours, paper) per controller across, and the kinematic
    lower bound of phi and theta for the path; ``window``: IAE over it (rows' "windows")."""
    out = []
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        runs = {r["controller"]: _in_window(r, window) for r in rows if r["scenario"] == scenario}
        with_paper = [c for c in controllers if runs.get(c, {}).get("paper")]   # Table 3 has values for
        head = ["State"]                                                          # the paper's forms only
        for c in controllers:
            head += [f"{c} (ours)"] + ([f"{c} (paper)"] if c in with_paper else [])
        head.append("bound")
        span = "the scenario's window" if window is None else f"{window[0]:g}-{window[1]:g} s"
        out += [f"### {scenario} (IAE over {span})", "", "| " + " | ".join(head) + " |",
                "|---" + "|---:" * (len(head) - 1) + "|"]
        bound = next(iter(runs.values()))["tilt_iae_bound"] if runs else {}
        for a in AXES:
            cells = [a]
            for c in controllers:
                r = runs.get(c)
                ours = "-" if r is None else _fmt(r["iae"][a]) + (" (crashed)" if r["crashed"] else "")
                paper = (r or {}).get("paper", {}).get(a) if r else None
                cells += [ours] + ([_fmt(paper)] if c in with_paper else [])
            cells.append(_fmt(bound.get(a)))
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def _in_window(row: dict, window) -> dict:
    """The row with its iae and tilt bound taken over ``window`` (None: as flown)."""
    if window is None:
        return row
    for w in row.get("windows", ()):
        if tuple(w["window"]) == tuple(window):
            return {**row, "iae": w["iae"], "tilt_iae_bound": w["tilt_iae_bound"]}
    raise ValueError(f"{row['scenario']} with {row['controller']}: the recorded run has no "
                     f"{window[0]:g}:{window[1]:g} window (flown before it was asked for): use a new --out")


def _table(args) -> int:
    """A campaign over controllers (ground/campaign_run.py), printed as a Table-3-style table."""
    from ground.campaign import Campaign, Grid, plan_campaign
    from ground.campaign_run import CampaignOptions, run_campaign
    from ground.scenario import Expectations

    controllers = [c.strip() for c in args.controllers.split(",") if c.strip()]
    known = controller_variants()
    bad = [c for c in controllers if c not in known]
    if not controllers:
        raise ValueError("--controllers: name at least one controller")
    if bad:
        raise ValueError(f"--controllers: unknown {', '.join(bad)} (expected some of {', '.join(known)})")
    # Judged by each scenario's own expectations only; all bad input is found before any flight.
    campaign = Campaign(name="table", scenarios=tuple(str(scenario_path(f).resolve()) for f in args.files),
                        grid=Grid(controller=tuple(dict.fromkeys(controllers))),
                        success=Expectations(no_crash=False))
    plan = plan_campaign(campaign, Path.cwd())
    out = Path(args.out)
    result = run_campaign(plan, CampaignOptions(out, args.workers, transport=args.transport,
                                                windows=tuple(args.window)))
    rows, failed = [], False
    for run in plan.runs:
        params, rec = run["params"], result["records"].get(run["run_id"])
        if rec is None or rec["error"] is not None:      # one failed run must not lose the others
            print(f"mq-scenario: {params['scenario']} with {params['controller']}: "
                  f"{rec['error'] if rec else 'not run'}", file=sys.stderr)
            failed = True
            continue
        scn, _ = plan.scenarios[params["scenario"]]
        paper = getattr(scn.paper, params["controller"], None)      # Table 3 has the paper's forms only
        rows.append({**rec, "scenario": params["scenario"], "controller": params["controller"],
                     "paper": {a: getattr(paper, a) for a in AXES} if paper is not None else {}})
        failed |= not rec["passed"]
    md = "\n".join(table_markdown(rows, controllers, w) for w in (args.window or [None]))
    (out / "table.md").write_text(md)
    (out / "table.json").write_text(json.dumps(rows, indent=2) + "\n")
    print(md)
    print(f"table: {out / 'table.md'}, {out / 'table.json'} (runs already in {out / 'runs.jsonl'} are "
          "not flown again: a new --out flies them afresh)")
    return 1 if failed else 0


def _list(_args) -> int:
    """The bundled scenarios, one a line: name and the first line of its description."""
    for name, path in bundled_scenarios().items():
        scn, _ = load_scenario(path)
        print(f"{name:24s} {scn.description.strip().splitlines()[0] if scn.description else ''}")
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse that reports a mistake as one line (main prints it) instead of usage + exit."""

    def error(self, message: str):
        raise ValueError(f"{message} (see {self.prog} --help)")


def _speedup(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a finite number >= 0 (0 = flat out)")
    return value


def _seed(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a seed >= 0")
    return value


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mq-scenario", description="Fly fault-injection scenarios and judge them.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="fly one scenario (a file, or a bundled name: see list)")
    r.add_argument("file", help="scenario YAML path, or the name of a bundled scenario")
    r.add_argument("--view", action="store_true", help="serve mq-view's live page on this run's vehicle")
    r.add_argument("--window", type=_window, action="append", default=[], metavar="START:END",
                   help="also report the IAE over START..END s after the mission start (repeatable)")
    r.add_argument("--out", help="output directory (default runs/<scenario name>)")
    r.add_argument("--controller", choices=CONTROLLERS)
    r.add_argument("--estimator", choices=("ekf", "complementary", "truth"))
    r.add_argument("--speedup", type=_speedup, default=0.0, help="times real time; 0 = flat out (default)")
    r.add_argument("--seed", type=_seed)
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    r.add_argument("--transport", choices=TRANSPORTS, default="udp",
                   help="udp: sim and autopilot as two programs (default); inprocess: one program, no HIL socket")
    t = sub.add_parser("table", help="run scenarios x controllers, print a Table-3-style table")
    t.add_argument("files", nargs="+")
    t.add_argument("--controllers", default=",".join(CONTROLLERS))
    t.add_argument("--out", default="runs/table")
    t.add_argument("--workers", type=_workers, help="parallel runs (default: the core count)")
    t.add_argument("--transport", choices=TRANSPORTS, default="inprocess")
    t.add_argument("--window", type=_window, action="append", default=[], metavar="START:END",
                   help="a table per window, s after the mission start (repeatable; default the scenario's)")
    c = sub.add_parser("campaign", help="run a campaign file: a grid or random draws of scenario runs")
    c.add_argument("file")
    c.add_argument("--out", required=True, help="output directory (runs.jsonl, summary.md, ...); resumes")
    c.add_argument("--workers", type=_workers,
                   help="parallel runs (default: the core count; half of it with --transport udp)")
    c.add_argument("--engine", choices=("local", "dask"), default="local")
    c.add_argument("--address", help="Dask scheduler address, e.g. tcp://host:8786 (default: a local cluster)")
    c.add_argument("--transport", choices=TRANSPORTS, default="inprocess")
    c.add_argument("--keep-logs", action="store_true", help="keep every run's tlog, not only the failed ones'")
    c.add_argument("--window", type=_window, action="append", default=[], metavar="START:END",
                   help="also record the IAE over START..END s after the mission start (repeatable)")
    sub.add_parser("list", help="the bundled scenarios, by name")
    return p


def _campaign(args) -> int:
    from ground.campaign import load_campaign
    from ground.campaign_run import CampaignOptions, run_campaign

    plan = load_campaign(args.file)
    opts = CampaignOptions(Path(args.out), args.workers, args.engine, args.address, args.transport,
                           args.keep_logs, tuple(args.window))
    try:
        result = run_campaign(plan, opts)
    except KeyboardInterrupt:
        print(f"mq-scenario: campaign interrupted; the finished runs are in {opts.out_dir / 'runs.jsonl'}: "
              "the same command runs the rest", file=sys.stderr)
        return 130
    out = opts.out_dir
    print(f"campaign {plan.campaign.name}: {result['done']} of {result['total']} runs finished "
          f"({result['ran']} now), {result['failed']} failed")
    print(f"runs: {out / 'runs.jsonl'}\nsummary: {out / 'summary.md'}, {out / 'summary.csv'}")
    return 0 if result["done"] == result["total"] else 1


def _window(text: str) -> tuple[float, float]:
    try:
        return parse_window(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _workers(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: expected at least 1 worker")
    return value


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        with signals_interrupt():        # kill -INT / -TERM stop the pair as Ctrl-C does
            return {"run": _run, "table": _table, "campaign": _campaign, "list": _list}[args.command](args)
    except (ConfigError, ValueError) as exc:
        print(f"mq-scenario: {exc}", file=sys.stderr)
        return 2
    except GroundError as exc:
        print(f"mq-scenario: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("mq-scenario: interrupted", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
