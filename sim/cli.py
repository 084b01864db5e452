"""The mq-sim command: run the plant over the HIL link, or check feasibility, or self-check.

    mq-sim [--airframe PATH] [--config PATH] [--hil HOST:PORT] [--speedup X] [--seed N]
           [--noise on|off] [--faults PATH] [--model rigid|paper] [--duration S]
           [--init-pos N,E,D] [--init-yaw RAD] [--summary FILE] [--start-on-stdin]
           [--wind-speed M_S] [--wind-dir DEG] [--wind-turb M_S] [--drag-area M2]
    mq-sim feasibility [--airframe PATH] [--faults PATH | --loss 1=0.95,2=0.95,5=0.5] [--relaxed]
    mq-sim selfcheck [--airframe PATH]

Exit codes: 0 success (feasibility: every configuration feasible); 1 a crash,
an infeasible configuration, a failed self-check or a port already in use; 2 a user mistake (bad
option, bad or missing file, port in use), reported in ONE line on stderr.
Defaults are found relative to the package (sim/app.py), not the cwd.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import signal
import sys
from pathlib import Path

from mqshared.airframe import load_airframe
from mqshared.mavlink_ids import HIL_PORT, LOOPBACK, SIM_COMPONENT, SYSTEM_ID, parse_endpoint
from mqshared.strict_yaml import ConfigError
from mqshared.udp_link import UdpLink
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import SimConfig, load_sim_config
from sim.faults import FaultSchedule, load_fault_schedule, parse_losses, schedule_states
from sim.link.hil import HilServer
from sim.physics import MODELS
from sim.physics.rotors import FAULT_MODELS
from sim.simulation import Simulation


class _Parser(argparse.ArgumentParser):
    """argparse that reports a mistake as one line (main prints it) instead of usage + exit."""

    def error(self, message: str):
        raise ValueError(f"{message} (see {self.prog} --help)")


def _nonneg_float(text: str) -> float:
    value = float(text)
    if not value >= 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number >= 0")
    return value


def _positive_float(text: str) -> float:
    value = _nonneg_float(text)
    if value == 0.0:
        raise argparse.ArgumentTypeError(f"{text!r} must be > 0")
    return value


def _seed(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 0")
    return value


def _ned(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"{text!r}: expected N,E,D in metres")
    n, e, d = (_finite(p) for p in parts)
    if d > 0.0:
        raise argparse.ArgumentTypeError(f"{text!r}: D = {d:g} is below the ground (NED, D <= 0)")
    return n, e, d


def _finite(text: str) -> float:
    value = float(text)
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def run_parser() -> _Parser:
    """The options of a run (also the in-process harness's sim options, mqharness/run.py)."""
    p = _Parser(prog="mq-sim", description="The modified-quadrotor plant over a lockstep MAVLink HIL link. "
                "Subcommands: 'mq-sim feasibility --help', 'mq-sim selfcheck'.")
    p.add_argument("--airframe", default=str(DEFAULT_AIRFRAME), help="plant truth (airframe YAML)")
    p.add_argument("--config", default=str(DEFAULT_CONFIG), help="sim settings YAML")
    p.add_argument("--hil", default=f"{LOOPBACK}:{HIL_PORT}", help="UDP address to listen on (HOST:PORT; port 0: any free one, reported)")
    p.add_argument("--speedup", type=_nonneg_float, default=1.0, help="times real time; 0 = flat out")
    p.add_argument("--seed", type=_seed, default=None, help="noise seed (default: the config's)")
    p.add_argument("--noise", choices=("on", "off"), default="on", help="off: ideal sensors")
    p.add_argument("--faults", default=None, help="fault schedule YAML (configs/faults/)")
    p.add_argument("--model", choices=MODELS, default="rigid", help="plant model")
    p.add_argument("--fault-model", choices=FAULT_MODELS, default="rotor",
                   help="how a loss acts: rotor (physical, default), box1_literal or hover_bias (the paper's "
                        "Box 1 as written / with W^2 frozen when the loss is set)")
    p.add_argument("--duration", type=_positive_float, default=None, help="stop after S s of sim time")
    p.add_argument("--init-pos", type=_ned, default=None, help="initial position N,E,D (m)")
    p.add_argument("--init-yaw", type=_finite, default=None, help="initial yaw (rad)")
    p.add_argument("--wind-speed", type=_nonneg_float, default=0.0, metavar="M_S",
                   help="steady wind speed (SIM_WIND_SPD, rigid model)")
    p.add_argument("--wind-dir", type=_finite, default=0.0, metavar="DEG",
                   help="direction the wind blows FROM, 0 north, 90 east (SIM_WIND_DIR)")
    p.add_argument("--wind-turb", type=_nonneg_float, default=0.0, metavar="M_S",
                   help="Dryden turbulence, 1-sigma horizontal gust (SIM_WIND_TURB)")
    p.add_argument("--drag-area", type=_nonneg_float, default=0.0, metavar="M2",
                   help="quadratic body drag area C_d A on the air-relative velocity (SIM_DRAG_CDA)")
    p.add_argument("--summary", default=None, metavar="FILE",
                   help="also write the run's summary (sim time, crash, real-time factor) as JSON")
    p.add_argument("--start-on-stdin", action="store_true",
                   help="load everything and bind the HIL port, then wait for one line on standard input "
                        "before serving (for launchers that start the sim while they prepare the vehicle)")
    return p


def simulation_from_args(args) -> tuple[SimConfig, Simulation]:
    """The sim config and a ready Simulation for parsed run options (ConfigError for bad files)."""
    config = load_sim_config(args.config)
    airframe = load_airframe(args.airframe)
    schedule = load_fault_schedule(args.faults) if args.faults else FaultSchedule()
    wind = {name: value for name, value in (("SIM_WIND_SPD", args.wind_speed), ("SIM_WIND_DIR", args.wind_dir),
                                            ("SIM_WIND_TURB", args.wind_turb), ("SIM_DRAG_CDA", args.drag_area))
            if value != 0.0}
    return config, build_simulation(config, airframe, args.model, schedule, args.seed, args.noise == "on",
                                    args.init_pos, args.init_yaw, args.fault_model, wind)


def _run(argv: list[str]) -> int:
    args = run_parser().parse_args(argv)
    config, sim = simulation_from_args(args)
    host, port = parse_endpoint(args.hil, listen=True)
    try:
        link = UdpLink(bind=(host, port), system_id=SYSTEM_ID, component_id=SIM_COMPONENT)
    except OSError as exc:
        # the address may be fine and taken by another sim: a failed operation, exit 1
        print(f"mq-sim: cannot listen on {host}:{port}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    with link:
        # Bound before the start line: the autopilot's HEARTBEATs wait in the socket, so
        # lockstep starts the moment the line comes (not at the autopilot's next call).
        if args.start_on_stdin:
            # For launchers that asked for any free port (--hil HOST:0): the one bound.
            bound = link.local_address
            print(f"sim: HIL port bound at {bound[0]}:{bound[1]}, waiting for the start line", flush=True)
        if args.start_on_stdin and not sys.stdin.readline():
            print("mq-sim: standard input closed before the start line: not starting", file=sys.stderr)
            return 1
        server = HilServer(sim, link, config.hil_timeout_s, args.speedup, args.duration)
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda *_: server.request_stop())
        summary = server.run()
    if args.summary:
        # For programs that run the sim (mq-scenario): facts, not a line to scrape.
        Path(args.summary).write_text(json.dumps(dataclasses.asdict(summary)) + "\n")
    return 1 if summary.crashed else 0


def _feasibility(argv: list[str]) -> int:
    p = _Parser(prog="mq-sim feasibility", description="Is hover feasible under these rotor faults?")
    p.add_argument("--airframe", default=str(DEFAULT_AIRFRAME))
    group = p.add_mutually_exclusive_group()
    group.add_argument("--faults", default=None, help="fault schedule YAML: every state it goes through")
    group.add_argument("--loss", default=None, help="e.g. 1=0.95,2=0.95,5=0.5 (motor=beta)")
    p.add_argument("--relaxed", action="store_true",
                   help="also answer for a relaxed (spinning) hover; exit 0 if either hover is feasible")
    args = p.parse_args(argv)
    # Imported here: scipy.optimize costs ~0.7 s to import, which every lockstep
    # run (and a scenario's 4 s budget) would otherwise pay at start-up.
    from sim.feasibility import assess, assess_relaxed, relaxed_report_lines, report_lines

    airframe = load_airframe(args.airframe)
    if args.faults:
        states = [(f"from t={s.t_s:.3f} s", s.losses, s.mass_scale)
                  for s in schedule_states(load_fault_schedule(args.faults))]
    else:
        states = [("faults", parse_losses(args.loss or ""), 1.0)]
    all_ok = True
    for label, losses, mass_scale in states:
        result = assess(airframe, losses, mass_scale)
        lines = report_lines(result, label)
        ok = result.feasible
        if args.relaxed:
            relaxed = assess_relaxed(dataclasses.replace(airframe, mass_kg=airframe.mass_kg * mass_scale), losses)
            lines += relaxed_report_lines(relaxed)
            ok |= relaxed.feasible
        all_ok &= ok
        print("\n".join(lines))
    return 0 if all_ok else 1


def _selfcheck(argv: list[str]) -> int:
    p = _Parser(prog="mq-sim selfcheck", description="Quick in-process check of the plant.")
    p.add_argument("--airframe", default=str(DEFAULT_AIRFRAME))
    args = p.parse_args(argv)
    from sim.selfcheck import run_selfcheck     # pulls in scipy (feasibility): only here

    checks = run_selfcheck(load_airframe(args.airframe))
    for c in checks:
        print(f"{'PASS' if c.passed else 'FAIL'}  {c.name}: {c.measured}")
    ok = all(c.passed for c in checks)
    print(f"selfcheck: {'PASS' if ok else 'FAIL'} ({sum(c.passed for c in checks)}/{len(checks)})")
    return 0 if ok else 1


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    commands = {"feasibility": _feasibility, "selfcheck": _selfcheck}
    try:
        if argv and argv[0] in commands:
            return commands[argv[0]](argv[1:])
        return _run(argv)
    except (ConfigError, ValueError) as exc:
        print(f"mq-sim: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:          # Ctrl-C before the lockstep loop took over the signal
        print("mq-sim: interrupted", file=sys.stderr)
        return 130
