"""A long-lived harness program that flies run after run (python -m mqharness.worker).

Campaigns start one per worker slot (ground/campaign_worker.py) instead of one
python -m mqharness.run per run, so the imports, the parsed configs' code and the
interpreter are paid once. The protocol, one JSON object or word per line:
- in on stdin: ``{"argv": [...], "log": PATH}``, a run with mqharness.run's options
  (its --start-on-stdin start line is the next line on stdin), its printed output
  going to PATH; at the end of input, or idle for IDLE_S, or when the parent is
  gone, the worker exits;
- out on stdout: ``{"exit": CODE}`` when the run is over (CODE as mqharness.run's
  exit code: 0 done, 1 crashed or failed, 2 bad input); the run's own output is
  never on stdout.
Each run is built from its options alone (mqharness/run.py build), as a fresh program
builds it; between runs the garbage collector is unfrozen and run, so one run's
objects never outlive it. A run that raises is reported as exit 1 with its traceback
in its log, and the worker then exits (the ground starts a new one): nothing of a
broken run is reused. SIGINT/SIGTERM stop the run in flight (it reports as usual)
or, when idle, end the worker.
Must not: write anything but protocol lines to stdout.
"""
from __future__ import annotations

import gc
import json
import os
import signal
import sys
import traceback

from mqharness.run import Harness, Lines, fly

IDLE_S = 1.0                # how often an idle worker checks that its parent is alive
IDLE_LIMIT_S = 3600.0       # an idle worker exits after this long without a run


class Worker:
    def __init__(self, lines: Lines, protocol):
        self.lines = lines
        self.protocol = protocol
        self.harness: Harness | None = None
        self.stop = False
        self.parent = os.getppid()

    def on_signal(self, *_):
        if self.harness is not None:
            self.harness.stop_requested = True
        else:
            self.stop = True

    def _next_request(self) -> dict | None:
        idle = 0.0
        while not self.stop and idle < IDLE_LIMIT_S:
            line = self.lines.get(IDLE_S)
            if line is None:
                idle += IDLE_S
                if os.getppid() != self.parent:
                    return None
                continue
            if not line:
                return None
            if line.strip():
                return json.loads(line)
        return None

    def serve(self) -> int:
        while (request := self._next_request()) is not None:
            code, broken = self._one(request)
            self.protocol.write(json.dumps({"exit": code}) + "\n")
            self.protocol.flush()
            if broken:
                return 1
            gc.unfreeze()                       # the run froze its objects (mqharness/run.py);
            gc.collect()                        # after the answer: the ground need not wait
        return 0

    def _one(self, request: dict) -> tuple[int, bool]:
        """Fly one run with its output in its log; (exit code, whether the worker is broken)."""
        saved = sys.stdout, sys.stderr
        broken = False
        with open(request["log"], "w") as log:
            sys.stdout = sys.stderr = log
            try:
                code = fly(list(request["argv"]), self.lines, lambda h: setattr(self, "harness", h))
            except SystemExit as exc:           # an option parser's own exit
                code = exc.code if isinstance(exc.code, int) else 2
            except Exception:                   # a bug, not a bad input: the log has it
                traceback.print_exc(file=log)
                code, broken = 1, True
            finally:
                log.flush()
                sys.stdout, sys.stderr = saved
                self.harness = None
        return code, broken


def main() -> int:
    # The protocol keeps the real stdout; anything else printing to fd 1 goes nowhere.
    protocol = os.fdopen(os.dup(sys.stdout.fileno()), "w")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    worker = Worker(Lines(0), protocol)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, worker.on_signal)
    try:
        return worker.serve()
    except (BrokenPipeError, ValueError) as exc:        # the ground went away or spoke nonsense
        print(f"mq-harness-worker: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
