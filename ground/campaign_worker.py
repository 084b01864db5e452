"""The campaign's long-lived harness program: one per worker slot, many runs each.

Owns the ground's side of mqharness/worker.py's protocol (see there): starting
``python -m mqharness.worker`` (a program: the ground never imports the harness),
handing it each run's options and start line, reading its ``{"exit": CODE}`` line,
and noticing when it died. ``HarnessWorker.launch`` is a RunOptions.harness
(ground/scenario_run.py): the run it returns behaves as a fresh harness program's
child to the run loop. A worker that died during a run counts in ``crashes`` and is
started afresh for the next; one that does not end a run within the stop wait is
killed. Every wait is bounded.
Must not: import mqharness, sim or autopilot.
"""
from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

_STOP_WAIT_S = 3.0
_CLOSE_WAIT_S = 5.0


class HarnessWorker:
    def __init__(self):
        self.proc: subprocess.Popen | None = None
        self.crashes = 0            # runs during which the program died (not killed by us)
        self._buf = b""

    def launch(self, argv: list[str], out_dir: Path) -> "WorkerRun":
        if self.proc is None or self.proc.poll() is not None:
            self._buf = b""
            self.proc = subprocess.Popen([sys.executable, "-m", "mqharness.worker"],
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        return WorkerRun(self, argv, Path(out_dir))

    def send(self, text: str) -> None:
        try:
            self.proc.stdin.write(text.encode() + b"\n")
            self.proc.stdin.flush()
        except OSError:                 # it died: the run's poll() reports it
            pass

    def exit_code(self, timeout_s: float = 0.0) -> int | None:
        """The run's exit code once its line came within ``timeout_s``; the program's own
        (negative for a signal) if it died; None while the run goes on."""
        proc = self.proc
        if proc is None:
            return -signal.SIGKILL
        if b"\n" not in self._buf and select.select((proc.stdout,), (), (), timeout_s)[0]:
            chunk = os.read(proc.stdout.fileno(), 4096)
            self._buf += chunk
            if not chunk:                                   # end of its output: it is gone
                return self._died()
        if b"\n" in self._buf:
            line, self._buf = self._buf.split(b"\n", 1)
            return int(json.loads(line)["exit"])
        if proc.poll() is not None:
            return self._died()
        return None

    def _died(self) -> int:
        self.crashes += 1
        try:
            code = self.proc.wait(_STOP_WAIT_S)
        except subprocess.TimeoutExpired:       # its output closed, yet it lives on: end it
            self.proc.kill()
            code = self.proc.wait(_STOP_WAIT_S)
        self._drop()
        return code

    def kill(self) -> None:
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait(_STOP_WAIT_S)
            self._drop()

    def _drop(self) -> None:
        for f in (self.proc.stdin, self.proc.stdout):
            try:
                f.close()
            except OSError:
                pass
        self.proc = None

    def close(self) -> None:
        """End the program: the end of its input, then (bounded) a kill."""
        if self.proc is None:
            return
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(_CLOSE_WAIT_S)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(_STOP_WAIT_S)
        self._drop()


class _Status:
    """poll() and returncode, as a subprocess.Popen of a fresh harness program has them."""

    def __init__(self, worker: HarnessWorker):
        self._worker = worker
        self.returncode: int | None = None

    def poll(self, timeout_s: float = 0.0) -> int | None:
        if self.returncode is None:
            self.returncode = self._worker.exit_code(timeout_s)
        return self.returncode


class WorkerRun:
    """One run in the worker, with the interface ground/scenario_run.py's _Child has."""

    name = "harness"

    def __init__(self, worker: HarnessWorker, argv: list[str], out_dir: Path):
        self.worker = worker
        self.log_path = out_dir / "harness.log"
        self.proc = _Status(worker)
        worker.send(json.dumps({"argv": list(argv), "log": str(self.log_path)}))

    def release(self) -> None:
        self.worker.send("start")

    def request_stop(self) -> None:
        if self.proc.poll() is None and self.worker.proc is not None:
            self.worker.proc.send_signal(signal.SIGINT)

    def stop(self, ask: bool = True) -> None:
        if self.proc.poll() is None:
            if ask:
                self.request_stop()
            deadline = time.monotonic() + _STOP_WAIT_S
            while self.proc.poll(max(0.0, deadline - time.monotonic())) is None:
                if time.monotonic() >= deadline:
                    self.worker.kill()
                    self.proc.returncode = -signal.SIGKILL
                    break

    def text(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except OSError:
            return ""
