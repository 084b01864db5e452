"""mq-gcs: the command-line ground station (console script ``mq-gcs = ground.cli:main``).

Owns: the argument grammar and the mapping of failures to exit codes and one-line
messages on stderr: bad input (ValueError, ConfigError, a bad option) exits 2, a
failed operation (GroundError: a vehicle that does not answer, a refused command)
exits 1, Ctrl-C exits 130. No traceback reaches the user for any of these.
The subcommands themselves are in ground/commands.py.

Must not: hold protocol logic (action/mission/param/failure modules do).
"""
from __future__ import annotations

import argparse
import math
import sys

from ground import commands, modes
from ground.connection import DEFAULT_URL
from ground.errors import GroundError
from ground.interrupts import signals_interrupt

PROG = "mq-gcs"


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line (exit 2) instead of usage + error."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def _floats(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected comma-separated numbers") from None


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a positive number")
    return value


def _mode_name(text: str) -> str:
    if text.upper() not in modes.SETTABLE:
        raise argparse.ArgumentTypeError(f"{text!r}: expected one of {', '.join(sorted(modes.SETTABLE))}")
    return text


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="Command-line ground station for the mq-sitl vehicle.")
    p.add_argument("--connect", default=DEFAULT_URL, metavar="URL",
                   help=f"MAVLink link (default {DEFAULT_URL}; udpout:127.0.0.1:14580 also works)")
    p.add_argument("--connect-timeout", type=_positive, default=10.0, metavar="S",
                   help="how long to wait for the vehicle's first HEARTBEAT (default 10 s)")
    p.add_argument("--tlog", metavar="FILE", help="also record this session into FILE (.tlog)")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("status", help="live status (mode, armed, position, attitude, rotors, faults)")
    s.add_argument("--once", action="store_true", help="print one snapshot and exit")
    s.set_defaults(func=commands.status)
    sub.add_parser("arm", help="arm the vehicle").set_defaults(func=commands.arm)
    s = sub.add_parser("disarm", help="disarm the vehicle")
    s.add_argument("--force", action="store_true", help="force a disarm in flight (param2 21196)")
    s.set_defaults(func=commands.disarm)
    s = sub.add_parser("takeoff", help="take off to ALT metres above home")
    s.add_argument("alt_m", type=_positive, metavar="ALT")
    s.set_defaults(func=commands.takeoff)
    sub.add_parser("land", help="land where you are").set_defaults(func=commands.land)
    sub.add_parser("rtl", help="return to launch").set_defaults(func=commands.rtl)
    s = sub.add_parser("mode", help=f"set a mode: {', '.join(modes.SETTABLE)}")
    s.add_argument("name", type=_mode_name)
    s.set_defaults(func=commands.mode)

    m = sub.add_parser("mission", help="upload/download/clear/start/convert missions")
    msub = m.add_subparsers(dest="mission_command", required=True, parser_class=_Parser)
    s = msub.add_parser("upload", help="upload a YAML path file or QGC WPL 110 file")
    s.add_argument("file")
    s.set_defaults(func=commands.mission_upload)
    s = msub.add_parser("download", help="download the mission (WPL 110 to FILE or stdout)")
    s.add_argument("file", nargs="?")
    s.set_defaults(func=commands.mission_download)
    msub.add_parser("clear", help="clear the vehicle's mission").set_defaults(func=commands.mission_clear)
    msub.add_parser("start", help="start the mission (AUTO.MISSION)").set_defaults(func=commands.mission_start)
    s = msub.add_parser("convert", help="convert a mission file to QGC WPL 110 (offline)")
    s.add_argument("file")
    s.add_argument("out")
    s.add_argument("--home", type=_floats, metavar="LAT,LON,ALT",
                   help="home (deg, deg, m MSL): write global-frame items around it plus the home line")
    s.set_defaults(func=commands.mission_convert, offline=True)

    s = sub.add_parser("fly", help="upload FILE, arm, start, and follow the flight")
    s.add_argument("file")
    s.add_argument("--timeout", type=float, default=600.0, metavar="S",
                   help="give up after S wall seconds (default 600)")
    s.set_defaults(func=commands.fly)

    f = sub.add_parser("fault", help="inject or clear actuator faults in the sim")
    fsub = f.add_subparsers(dest="fault_command", required=True, parser_class=_Parser)
    s = fsub.add_parser("inject", help="a total (--off) or partial (--loss BETA) loss of a motor")
    s.add_argument("--motor", type=int, required=True, metavar="N", help="motor 1..6")
    kind = s.add_mutually_exclusive_group(required=True)
    kind.add_argument("--off", action="store_true", help="total loss (beta = 1)")
    kind.add_argument("--loss", type=float, metavar="BETA", help="loss of effectiveness 0..1")
    s.add_argument("--at", type=float, metavar="T", help="apply at sim time T seconds (default: now)")
    s.set_defaults(func=commands.fault_inject)
    s = fsub.add_parser("clear", help="heal a motor (default all) and cancel its scheduled fault")
    s.add_argument("--motor", type=int, metavar="N")
    s.set_defaults(func=commands.fault_clear)

    pp = sub.add_parser("params", help="list/get/set parameters of the vehicle and the sim")
    psub = pp.add_subparsers(dest="params_command", required=True, parser_class=_Parser)
    s = psub.add_parser("list")
    s.add_argument("--component", choices=("vehicle", "sim", "all"), default="all")
    s.set_defaults(func=commands.params_list)
    s = psub.add_parser("get")
    s.add_argument("name")
    s.set_defaults(func=commands.params_get)
    s = psub.add_parser("set")
    s.add_argument("name")
    s.add_argument("value", type=float)
    s.set_defaults(func=commands.params_set)

    s = sub.add_parser("log", help="record everything into FILE.tlog")
    s.add_argument("file")
    s.add_argument("--duration", type=float, metavar="S", help="stop after S wall seconds (default: Ctrl-C)")
    s.set_defaults(func=commands.log)
    s = sub.add_parser("report", help="IAE table of a flight log (offline)")
    s.add_argument("file")
    s.add_argument("--t0", type=float, metavar="S", help="window start, sim s (default: mission start)")
    s.add_argument("--duration", type=float, metavar="S", help="window length, s (default: to the end)")
    s.add_argument("--window", metavar="START:END",
                   help="the window as s after the mission start (instead of --t0/--duration), e.g. 15:30")
    s.add_argument("--json", action="store_true", help="print the result as JSON")
    s.set_defaults(func=commands.report, offline=True)
    s = sub.add_parser("plot", help="the paper's figures from one or several logs (offline)")
    s.add_argument("files", nargs="+", metavar="FILE.tlog")
    s.add_argument("--out", default="figures", metavar="DIR")
    s.add_argument("--labels", metavar="A,B,...",
                   help="legend names, one per log (default: file names, with their folder where they repeat)")
    s.set_defaults(func=commands.plot, offline=True)
    return p


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:            # --help, or a usage error already reported in one line
        return int(exc.code or 0)
    try:
        with signals_interrupt():        # kill -INT / -TERM end a command as Ctrl-C does
            if getattr(args, "offline", False):
                return args.func(args)
            return commands.with_connection(args)
    except ValueError as exc:            # includes ConfigError: the user's input
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 2
    except GroundError as exc:
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
