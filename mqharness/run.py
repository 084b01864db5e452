"""The in-process pair as a program: sim and vehicle in one process, the ground over UDP.

    python -m mqharness.run [VEHICLE OPTIONS] --sim [SIM OPTIONS]

VEHICLE OPTIONS are mq-autopilot's (--gcs, --gcs-listen, --controller, --estimator,
--autostart-at, ...), SIM OPTIONS mq-sim's (--seed, --noise, --model, --faults,
--duration, --summary, --start-on-stdin, --speedup, ...); both parsed by those
programs' own parsers, so they mean the same. There is no HIL socket (--hil is
refused): each period goes through mqharness/lockstep.py. The ground link is the
autopilot's own (autopilot/app.py GroundPort): telemetry to --gcs and whoever
talks to --gcs-listen, so mq-scenario records the same tlog either way.

Owns: the wall clock, the ground socket, stdin, signals and printing. Exit codes
as mq-sim's: 0 done, 1 the plant crashed (or a socket could not be opened), 2 bad input.
Every wait is a bounded select().
"""
from __future__ import annotations

import dataclasses
import gc
import json
import os
import select
import signal
import sys
import time
from pathlib import Path

from autopilot import cli as vehicle_cli
from autopilot.app import GroundPort, LinkError, say
from autopilot.vehicle import Outbox, Vehicle
from mqharness.lockstep import LockstepPair
from mqshared.mavlink_ids import parse_endpoint
from mqshared.strict_yaml import ConfigError
from sim import cli as sim_cli
from sim.link.hil import Pacer, RunSummary

_TICK_S = 0.02           # wall-time housekeeping period, as autopilot/app.py
_SIM_SPLIT = "--sim"


class Lines:
    """Lines from a file descriptor, read with os.read so that select() and the buffer agree
    (a buffered file's readline() may hold the next line where select() cannot see it)."""

    def __init__(self, fd: int):
        self.fd = fd
        self._buf = b""
        self.eof = False

    def fileno(self) -> int:
        return self.fd

    def take(self) -> bytes | None:
        """A whole buffered line (with its newline), b"" at the end of input, else None."""
        if b"\n" in self._buf:
            line, self._buf = self._buf.split(b"\n", 1)
            return line + b"\n"
        return b"" if self.eof else None

    def read_ready(self) -> bytes | None:
        """Read what select() said is there (one os.read), then take()."""
        chunk = os.read(self.fd, 65536)
        self.eof = self.eof or not chunk
        self._buf += chunk
        return self.take()

    def get(self, timeout_s: float) -> bytes | None:
        """The next line (b"" at the end of input), or None if none came within ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        line = self.take()
        while line is None:
            left = deadline - time.monotonic()
            if left <= 0.0 or not select.select((self.fd,), (), (), left)[0]:
                return None
            line = self.read_ready()
        return line


class Harness:
    def __init__(self, pair: LockstepPair, ground: GroundPort, speedup: float, duration_s: float | None):
        self.pair = pair
        self.ground = ground
        self.speedup = speedup
        self.duration_usec = None if duration_s is None else round(duration_s * 1e6)
        self.stop_requested = False

    def _out(self, box: Outbox, now: float, hold: bool = True) -> None:
        self.ground.queue(box.gcs, now, hold)
        if box.log:
            say(box.log)

    def _serve_ground(self, now: float) -> None:
        for box in self.ground.receive(self.pair.vehicle, now):
            self._out(self.pair.to_sim(box, now), now, hold=False)

    def _tick(self, now: float) -> None:
        self._out(self.pair.to_sim(self.pair.vehicle.on_wall_tick(now), now), now, hold=False)

    def wait_for_start_line(self, lines: Lines) -> bool:
        """Serve the ground (mission uploads) until a line comes on ``lines``; False on EOF or stop."""
        line = lines.take()
        while not self.stop_requested and line is None:
            ready = select.select((self.ground.link, lines), (), (), _TICK_S)[0]
            now = time.monotonic()
            if self.ground.link in ready:
                self._serve_ground(now)
            self._tick(now)
            self.ground.send_when_due(now)
            if lines in ready:
                line = lines.read_ready()
        return bool(line) and not self.stop_requested

    def run(self) -> RunSummary:
        pair, ground = self.pair, self.ground
        sim = pair.sim
        steps0 = sim.steps
        gc.freeze()                     # start-up objects are permanent (as both programs do)
        wall0 = time.perf_counter()
        pacer = Pacer(wall0)
        next_tick = 0.0
        link = (ground.link,)
        while not self.stop_requested and (self.duration_usec is None or sim.time_usec < self.duration_usec):
            now = time.monotonic()
            self._out(pair.step(now), now)
            for _level, text in sim.notices:
                print(text, flush=True)
            if select.select(link, (), (), 0.0)[0]:
                self._serve_ground(now)
            if now >= next_tick:
                next_tick = now + _TICK_S
                self._tick(now)
            if self.speedup > 0.0:
                pacer.pace(sim.period_usec * 1e-6 / self.speedup)
        if ground.pending:
            ground.send(time.monotonic())
        wall = time.perf_counter() - wall0
        sim_s = (sim.steps - steps0) * sim.physics_dt_usec * 1e-6
        plant = sim.plant
        summary = RunSummary(sim.time_usec * 1e-6, sim.steps, wall, sim_s / wall if wall > 0 else 0.0,
                             plant.crashed, plant.crash_reason, 0, 0, 0, sim.bad_controls)
        print(summary.line(), flush=True)
        return summary


def _split(argv: list[str]) -> tuple[list[str], list[str]]:
    if _SIM_SPLIT in argv:
        i = argv.index(_SIM_SPLIT)
        vehicle_argv, sim_argv = argv[:i], argv[i + 1:]
    else:
        vehicle_argv, sim_argv = argv, []
    if any(a == "--hil" or a.startswith("--hil=") for a in vehicle_argv + sim_argv):
        raise ValueError("--hil: the in-process pair has no HIL socket")
    return vehicle_argv, sim_argv


def build(argv: list[str]):
    """The harness for these options and its sim options; ConfigError or ValueError for bad
    input, LinkError when the ground socket cannot be opened. Everything a run holds is
    made here, from the options alone: a long-lived worker (mqharness/worker.py) that
    builds run after run this way flies each as a fresh program would."""
    vehicle_argv, sim_argv = _split(argv)
    vargs = vehicle_cli.parser().parse_args(vehicle_argv)
    sargs = sim_cli.run_parser().parse_args(sim_argv)
    settings = vehicle_cli.settings_from_args(vargs)
    _config, sim = sim_cli.simulation_from_args(sargs)
    gcs, listen = parse_endpoint(vargs.gcs), parse_endpoint(vargs.gcs_listen, listen=True)
    ground = GroundPort(gcs, listen)
    say([f"{settings.controller} controller, {settings.estimator} estimator; in-process sim, "
         f"ground tools to {gcs[0]}:{gcs[1]} and on {listen[0]}:{listen[1]}"])
    return Harness(LockstepPair(sim, Vehicle(settings)), ground, sargs.speedup, sargs.duration), sargs


def fly(argv: list[str], lines: Lines, on_harness=lambda harness: None) -> int:
    """One run of the program (its exit code), the start line read from ``lines``;
    ``on_harness`` is told the harness before it flies (for signal handlers)."""
    try:
        harness, sargs = build(argv)
    except (ConfigError, ValueError) as exc:
        print(f"mq-harness: {exc}", file=sys.stderr)
        return 2
    except LinkError as exc:
        print(f"mq-harness: {exc}", file=sys.stderr)
        return 1
    on_harness(harness)
    try:
        if sargs.start_on_stdin and not harness.wait_for_start_line(lines):
            print("mq-harness: standard input closed before the start line: not starting", file=sys.stderr)
            return 1
        summary = harness.run()
    finally:
        harness.ground.close()
    if sargs.summary:
        Path(sargs.summary).write_text(json.dumps(dataclasses.asdict(summary)) + "\n")
    say([f"stopped at sim time {harness.pair.vehicle.sim_time_s:.3f} s"])
    return 1 if summary.crashed else 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)

    def on_harness(harness: Harness) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda *_: setattr(harness, "stop_requested", True))
    return fly(argv, Lines(0), on_harness)      # fd 0: standard input


if __name__ == "__main__":
    sys.exit(main())
