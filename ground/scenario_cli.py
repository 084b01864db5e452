"""mq-scenario: fly scripted fault-injection scenarios and judge them (console script).

  mq-scenario run FILE [--out DIR] [--controller NAME] [--estimator NAME] [--speedup X] [--seed N]
  mq-scenario table FILES... [--controllers at2fbc,gfdtsmc,ibsmc,bc,pid] [--out DIR]

``run`` exits 0 when every expectation holds, 1 when one fails (or the run
itself fails), 2 for bad input. ``table`` runs each scenario with each
controller and prints a Table-3-style markdown table with the paper's published
values beside ours (and writes DIR/table.json and DIR/table.md).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ground.errors import GroundError
from ground.interrupts import signals_interrupt
from ground.report import AXES, UNITS
from ground.scenario import CONTROLLERS, load_scenario
from ground.scenario_run import RunOptions, run_scenario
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
    for c in r["expectations"]:
        lines.append(f"  {'PASS' if c['passed'] else 'FAIL'}  {c['name']}: {_fmt_value(c['value'])} "
                     f"(limit {_fmt_value(c['limit'])})")
    lines.append(f"\n{'PASSED' if r['passed'] else 'FAILED'}")
    return "\n".join(lines)


def _fmt_value(v) -> str:
    return str(v) if isinstance(v, bool) else _fmt(v)


def _run(args) -> int:
    scn, items = load_scenario(args.file)
    out = Path(args.out) if args.out else Path("runs") / scn.name
    report = run_scenario(scn, items, RunOptions(out, args.controller, args.estimator, args.speedup, args.seed,
                                                 figures=not args.no_figures))
    print(summary_text(report))
    print(f"\nreport: {out / 'report.json'}\nlog: {out / 'flight.tlog'}")
    if report.get("figures"):
        print(f"figures: {', '.join(report['figures'])}")
    return 0 if report["passed"] else 1


def table_markdown(rows: list[dict], controllers: list[str]) -> str:
    """One block per scenario: axes down, (ours, paper) per controller across."""
    out = []
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        runs = {r["controller"]: r for r in rows if r["scenario"] == scenario}
        head = ["State"]
        for c in controllers:
            head += [f"{c} (ours)", f"{c} (paper)"]
        out += [f"### {scenario}", "", "| " + " | ".join(head) + " |", "|---" + "|---:" * (len(head) - 1) + "|"]
        for a in AXES:
            cells = [a]
            for c in controllers:
                r = runs.get(c)
                ours = "-" if r is None else _fmt(r["iae"][a]) + (" (crashed)" if r["crashed"] else "")
                paper = (r or {}).get("paper", {}).get(a) if r else None
                cells += [ours, _fmt(paper)]
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def _table(args) -> int:
    controllers = [c.strip() for c in args.controllers.split(",") if c.strip()]
    bad = [c for c in controllers if c not in CONTROLLERS]
    if not controllers:
        raise ValueError("--controllers: name at least one controller")
    if bad:
        raise ValueError(f"--controllers: unknown {', '.join(bad)} (expected some of {', '.join(CONTROLLERS)})")
    loaded = [load_scenario(f) for f in args.files]        # all bad input is found before any flight
    out = Path(args.out)
    rows, failed = [], False
    for scn, items in loaded:
        for c in controllers:
            print(f"flying {scn.name} with {c} ...", flush=True)
            try:
                r = run_scenario(scn, items, RunOptions(out / scn.name / c, controller=c, figures=False))
            except GroundError as exc:          # one failed run must not lose the others
                print(f"mq-scenario: {exc}", file=sys.stderr)
                failed = True
                continue
            paper = getattr(scn.paper, c, None)
            r["paper"] = {a: getattr(paper, a) for a in AXES} if paper is not None else {}
            rows.append(r)
            failed |= not r["passed"]
    md = table_markdown(rows, controllers)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table.md").write_text(md)
    (out / "table.json").write_text(json.dumps(rows, indent=2) + "\n")
    print(md)
    print(f"table: {out / 'table.md'}, {out / 'table.json'}")
    return 1 if failed else 0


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
    r = sub.add_parser("run", help="fly one scenario file")
    r.add_argument("file")
    r.add_argument("--out", help="output directory (default runs/<scenario name>)")
    r.add_argument("--controller", choices=CONTROLLERS)
    r.add_argument("--estimator", choices=("ekf", "complementary", "truth"))
    r.add_argument("--speedup", type=_speedup, default=0.0, help="times real time; 0 = flat out (default)")
    r.add_argument("--seed", type=_seed)
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    t = sub.add_parser("table", help="run scenarios x controllers, print a Table-3-style table")
    t.add_argument("files", nargs="+")
    t.add_argument("--controllers", default=",".join(CONTROLLERS))
    t.add_argument("--out", default="runs/table")
    return p


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        with signals_interrupt():        # kill -INT / -TERM stop the pair as Ctrl-C does
            return _run(args) if args.command == "run" else _table(args)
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
