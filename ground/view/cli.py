"""mq-view: a live browser view of a flight (console script ``mq-view = ground.view.cli:main``).

  mq-view [--connect URL] [--port 8765] [--control]     one more ground peer of a running mq-sitl
  mq-view --replay FILE.tlog [--speed X]                 play a recorded flight into the same page

Owns: the argument grammar, opening the source before serving (a bad URL or file is one line,
exit 2; a port in use exit 1), binding 127.0.0.1 only, printing the URL with its per-start
token, and stopping cleanly on Ctrl-C / SIGTERM (exit 0).

Must not: decode MAVLink or build pages (frames.py, server.py).
"""
from __future__ import annotations

import argparse
import asyncio
import math
import signal
import sys

from ground.connection import DEFAULT_URL
from ground.errors import GroundError
from mqshared.mavlink_ids import AUTOPILOT_GCS_PORT, LOOPBACK

PROG = "mq-view"
PEER_URL = f"udpout:{LOOPBACK}:{AUTOPILOT_GCS_PORT}"     # the vehicle's port for further ground tools
DEFAULT_PORT = 8765


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def _number(lo: float, hi: float):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and lo < value <= hi):
            raise argparse.ArgumentTypeError(f"{text!r}: expected a number in ({lo:g}, {hi:g}]")
        return value
    return parse


def _port(text: str) -> int:
    if not text.isdigit() or int(text) > 65535:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a port 0..65535 (0 = any free port)")
    return int(text)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="Live browser view of a flight (serves http://127.0.0.1 only).")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--connect", default=DEFAULT_URL, metavar="URL",
                     help=f"MAVLink link to the vehicle (default {DEFAULT_URL}; with mq-gcs on that port "
                          f"use {PEER_URL})")
    src.add_argument("--replay", metavar="FILE.tlog", help="play a recorded flight instead")
    p.add_argument("--speed", type=_number(0.0, 1000.0), default=1.0, metavar="X",
                   help="replay at X times sim time (default 1)")
    p.add_argument("--port", type=_port, default=DEFAULT_PORT, help=f"HTTP port (default {DEFAULT_PORT}; 0 = any)")
    p.add_argument("--rate", type=_number(1.0, 60.0), default=20.0, metavar="HZ",
                   help="frames per second sent to the page (default 20)")
    p.add_argument("--control", action="store_true",
                   help="show the control panel (arm, mission start, RTL, land, faults); live only")
    return p


async def _serve(server, port: int) -> None:
    from aiohttp import web
    runner = web.AppRunner(server.app(), handle_signals=False, access_log=None)
    await runner.setup()
    site = web.TCPSite(runner, LOOPBACK, port)
    try:
        await site.start()
    except OSError as exc:
        await runner.cleanup()
        raise GroundError(f"cannot listen on {LOOPBACK}:{port}: {exc.strerror or exc} (try --port 0)") from None
    server.port = runner.addresses[0][1]
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):      # before the URL: whoever reads it may stop us at once
        loop.add_signal_handler(sig, stop.set)
    print(f"{PROG}: serving {server.source.kind} view on http://{LOOPBACK}:{server.port}/?token={server.token}",
          flush=True)
    try:
        await stop.wait()
    finally:
        await runner.cleanup()


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        from ground.view.server import ViewServer, new_token
        from ground.view.sources import LiveSource, ReplaySource
    except ImportError as exc:
        print(f"{PROG}: needs the 'view' extra (pip install -e '.[view]'): {exc}", file=sys.stderr)
        return 2
    if args.control and args.replay:
        print(f"{PROG}: --control needs a live vehicle, not --replay", file=sys.stderr)
        return 2
    try:
        source = ReplaySource(args.replay, args.speed) if args.replay else LiveSource(args.connect)
    except ValueError as exc:
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 2
    except GroundError as exc:
        hint = f"; beside another ground station use --connect {PEER_URL}" if "in use" in str(exc) else ""
        print(f"{PROG}: {exc}{hint}", file=sys.stderr)
        return 1
    server = ViewServer(source, new_token(), control=args.control, rate_hz=args.rate)
    source.start()
    try:
        asyncio.run(_serve(server, args.port))
    except GroundError as exc:
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        pass
    finally:
        source.stop()
    return 0
