"""mq-sitl: start the sim and the autopilot as a supervised pair (console script ``ground.sitl:main``).

Owns: the two child command lines (the contract with sim/ and autopilot/),
starting them with this interpreter (sys.executable), passing their output
through with a ``[sim]`` / ``[autopilot]`` prefix, noticing when either dies, and
stopping both: SIGINT, then SIGTERM, then SIGKILL, each with a bounded wait. It
says why it stopped (Ctrl-C, or which child exited, its exit code and its last
stderr line) and prints how to connect MAVProxy, QGroundControl and MAVSDK.

Reusable: ``launch(SitlOptions(...)) -> SitlPair`` starts the pair and returns
the handles; ``SitlPair`` works with any commands. (The scenario runner starts its
children itself: it logs them to files and orders their start around the upload.)
Children run in their own sessions so that a terminal Ctrl-C reaches only the
launcher, which then stops them in order.

Must not: import sim/ or autopilot/ (they are programs, started as processes).
"""
from __future__ import annotations

import argparse
import math
import collections
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ground.interrupts import signals_interrupt
from mqshared.mavlink_ids import AUTOPILOT_GCS_PORT, GCS_PORT, HIL_PORT, LOOPBACK, parse_endpoint

Echo = Callable[[str, str, str], None]     # (child name, "stdout" | "stderr", line)


def print_echo(name: str, stream: str, line: str) -> None:
    print(f"[{name}] {line}", file=sys.stderr if stream == "stderr" else sys.stdout, flush=True)


@dataclass(frozen=True)
class SitlOptions:
    speedup: float = 1.0
    controller: str = "at2fbc"
    estimator: str = "ekf"
    seed: int = 0
    noise: str = "on"
    faults: str | None = None
    model: str = "rigid"
    gcs: str = f"{LOOPBACK}:{GCS_PORT}"
    hil: str = f"{LOOPBACK}:{HIL_PORT}"
    sim_args: tuple[str, ...] = ()          # extra options for the sim (e.g. --init-yaw)
    autopilot_args: tuple[str, ...] = ()


def sim_command(opts: SitlOptions, python: str = sys.executable) -> list[str]:
    cmd = [python, "-m", "sim", "--hil", opts.hil, "--speedup", f"{opts.speedup:g}",
           "--seed", str(opts.seed), "--noise", opts.noise]
    if opts.faults:
        cmd += ["--faults", str(opts.faults)]
    return cmd + ["--model", opts.model, *opts.sim_args]


def autopilot_command(opts: SitlOptions, python: str = sys.executable) -> list[str]:
    return [python, "-m", "autopilot", "--hil", opts.hil, "--gcs", opts.gcs,
            "--controller", opts.controller, "--estimator", opts.estimator, *opts.autopilot_args]


@dataclass(frozen=True)
class ChildExit:
    name: str
    returncode: int | None          # None: still running (could not be stopped)
    last_stderr: str

    def describe(self) -> str:
        code = "is still running" if self.returncode is None else (
            f"was killed by signal {-self.returncode}" if self.returncode < 0
            else f"exited with code {self.returncode}")
        last = f" (last stderr line: {self.last_stderr})" if self.last_stderr else ""
        return f"{self.name} {code}{last}"


class Child:
    """One supervised process; its output lines go to ``echo`` and the stderr tail is kept."""

    def __init__(self, name: str, argv: list[str], echo: Echo | None = print_echo, env=None):
        self.name, self.argv = name, list(argv)
        self._echo = echo
        self._tail: collections.deque[str] = collections.deque(maxlen=20)
        try:
            self.popen = subprocess.Popen(self.argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                          stderr=subprocess.PIPE, text=True, bufsize=1, env=env,
                                          start_new_session=True)
        except OSError as exc:
            raise RuntimeError(f"cannot start {name} ({self.argv[0]}): {exc.strerror}") from None
        self._readers = [threading.Thread(target=self._read, args=(pipe, stream), daemon=True)
                         for pipe, stream in ((self.popen.stdout, "stdout"), (self.popen.stderr, "stderr"))]
        for reader in self._readers:
            reader.start()

    def _read(self, pipe, stream: str) -> None:
        for line in pipe:
            line = line.rstrip("\n")
            if stream == "stderr" and line.strip():
                self._tail.append(line)
            if self._echo is not None:
                self._echo(self.name, stream, line)

    def poll(self) -> int | None:
        return self.popen.poll()

    def exit_info(self) -> ChildExit:
        if self.popen.poll() is not None:
            for reader in self._readers:          # the pipes close at exit: let the tail arrive
                reader.join(timeout=1.0)
        return ChildExit(self.name, self.popen.poll(), self._tail[-1] if self._tail else "")

    @property
    def pid(self) -> int:
        return self.popen.pid


class SitlPair:
    """Supervises children started in order; stop() ends them all, politely first."""

    def __init__(self, commands: list[tuple[str, list[str]]], echo: Echo | None = print_echo, env=None):
        self._commands, self._echo, self._env = commands, echo, env
        self.children: list[Child] = []

    def start(self) -> "SitlPair":
        try:
            for name, argv in self._commands:
                self.children.append(Child(name, argv, self._echo, self._env))
        except RuntimeError:
            self.stop()
            raise
        return self

    def poll(self) -> ChildExit | None:
        """The first child that has exited, if any."""
        for child in self.children:
            if child.poll() is not None:
                return child.exit_info()
        return None

    def wait(self, timeout_s: float | None = None, period_s: float = 0.05) -> ChildExit | None:
        """Block until a child exits (its ChildExit) or ``timeout_s`` passes (None)."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while (gone := self.poll()) is None:
            if deadline is not None and time.monotonic() >= deadline:
                return None
            time.sleep(period_s)
        return gone

    def stop(self, sigint_wait_s: float = 5.0, sigterm_wait_s: float = 3.0,
             sigkill_wait_s: float = 2.0) -> list[ChildExit]:
        """SIGINT every running child, then SIGTERM, then SIGKILL, each with a bounded wait."""
        for sig, wait_s in ((signal.SIGINT, sigint_wait_s), (signal.SIGTERM, sigterm_wait_s),
                            (signal.SIGKILL, sigkill_wait_s)):
            running = [c for c in self.children if c.poll() is None]
            if not running:
                break
            for child in running:
                try:
                    child.popen.send_signal(sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait_s
            while any(c.poll() is None for c in running) and time.monotonic() < deadline:
                time.sleep(0.02)
        return [c.exit_info() for c in self.children]

    def __enter__(self) -> "SitlPair":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def launch(opts: SitlOptions, echo: Echo | None = print_echo, env=None) -> SitlPair:
    """Start ``python -m sim`` then ``python -m autopilot`` with ``opts``; return the running pair."""
    return SitlPair([("sim", sim_command(opts)), ("autopilot", autopilot_command(opts))], echo, env).start()


def connection_help(opts: SitlOptions) -> str:
    host, port = parse_endpoint(opts.gcs)
    return "\n".join([
        f"The vehicle (system 1) sends telemetry to {host}:{port}; connect ONE listening ground tool:",
        f"  mq-gcs          mq-gcs --connect udpin:{host}:{port} status",
        f"  MAVProxy        mavproxy.py --master=udpin:{host}:{port}",
        f"  QGroundControl  listens on UDP {port} by default (Application Settings > Comm Links > UDP)",
        f"  MAVSDK (4.x)    await Mavsdk(Configuration.create_with_component_type("
        f"ComponentType.GROUND_STATION)).add_any_connection(\"udpin://{host}:{port}\")",
        f"A second tool can talk to the vehicle's own port instead: udpout:{LOOPBACK}:{AUTOPILOT_GCS_PORT}",
        f"  (mq-gcs --connect udpout:{LOOPBACK}:{AUTOPILOT_GCS_PORT}, "
        f"mavproxy.py --master=udpout:{LOOPBACK}:{AUTOPILOT_GCS_PORT}, "
        f"MAVSDK \"udpout://{LOOPBACK}:{AUTOPILOT_GCS_PORT}\")",
        "Ctrl-C stops both programs.",
    ])


def run(opts: SitlOptions, commands: list[tuple[str, list[str]]] | None = None,
        echo: Echo | None = print_echo) -> int:
    """Start, supervise and stop the pair; 0 after Ctrl-C / SIGTERM, 1 when a child died on its own."""
    commands = commands or [("sim", sim_command(opts)), ("autopilot", autopilot_command(opts))]
    pair = SitlPair(commands, echo)
    # SIGTERM (a service manager, a test) and SIGINT end us like Ctrl-C: the children
    # are stopped first (ground/interrupts.py).
    with signals_interrupt():
        return _supervise(pair, opts)


def _supervise(pair: SitlPair, opts: SitlOptions) -> int:
    gone = None
    try:
        try:
            pair.start()
        except RuntimeError as exc:
            print(f"mq-sitl: {exc}", file=sys.stderr)
            return 1
        print(f"mq-sitl: started {' and '.join(f'{c.name} (pid {c.pid})' for c in pair.children)}: "
              f"speedup {opts.speedup:g}, controller {opts.controller}, estimator {opts.estimator}, "
              f"model {opts.model}, noise {opts.noise}, seed {opts.seed}", flush=True)
        print(connection_help(opts), flush=True)
        gone = pair.wait()
        why = gone.describe()
    except KeyboardInterrupt:
        why = "interrupted"
    finally:
        others = [e for e in pair.stop() if gone is None or e.name != gone.name]
    stopped = ", ".join(f"{e.name} ({'stopped' if e.returncode is not None else 'NOT stopped'})" for e in others)
    print(f"mq-sitl: {why}; stopping: {stopped or 'nothing left running'}", file=sys.stderr, flush=True)
    if gone is None:
        return 0
    return 2 if gone.returncode == 2 else 1       # a child refusing its input is a bad input


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    d = SitlOptions()
    p = _Parser(prog="mq-sitl", description="Start the mq-sim plant and the mq-autopilot vehicle together.")
    p.add_argument("--speedup", type=float, default=d.speedup, help="x real time; 0 = as fast as possible")
    # The same names the programs accept (they are programs: their lists are not imported).
    p.add_argument("--controller", default=d.controller, choices=("at2fbc", "bc", "ibsmc", "gfdtsmc", "pid"))
    p.add_argument("--estimator", default=d.estimator, choices=("ekf", "complementary", "truth"),
                   help="ekf (sensors: the error-state EKF) | complementary (sensors: the baseline) | truth")
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--noise", choices=("on", "off"), default=d.noise)
    p.add_argument("--faults", metavar="PATH", help="the sim's fault schedule (YAML)")
    p.add_argument("--model", choices=("rigid", "paper"), default=d.model)
    p.add_argument("--gcs", default=d.gcs, metavar="HOST:PORT", help="where the vehicle sends telemetry")
    return p


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        if not (args.speedup >= 0.0 and math.isfinite(args.speedup)):
            raise ValueError(f"--speedup {args.speedup}: expected a finite number >= 0 (0 = as fast as possible)")
        if args.seed < 0:
            raise ValueError(f"--seed {args.seed}: expected >= 0")
        if args.faults is not None and not Path(args.faults).is_file():
            raise ValueError(f"{args.faults}: file not found")
        host, port = parse_endpoint(args.gcs)
    except ValueError as exc:
        print(f"mq-sitl: {exc}", file=sys.stderr)
        return 2
    opts = SitlOptions(args.speedup, args.controller, args.estimator, args.seed, args.noise,
                       args.faults, args.model, f"{host}:{port}")
    return run(opts)


if __name__ == "__main__":
    raise SystemExit(main())
