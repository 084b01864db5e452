"""Ctrl-C, ``kill -INT`` and ``kill -TERM`` end a ground program the same way.

Owns: turning SIGINT and SIGTERM into KeyboardInterrupt for the length of a
command, and putting the previous handlers back. Why explicitly: a shell
script's ``mq-sitl &`` starts the program with SIGINT ignored (POSIX, for
background commands), so ``kill -INT`` did nothing; and SIGTERM's default ends
the process without the cleanup a KeyboardInterrupt runs (a recorded tlog's
last buffered frames written, the pair's children stopped).

Must be entered from the main thread (Python's signal rule).
"""
from __future__ import annotations

import contextlib
import signal
from typing import Iterator


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


@contextlib.contextmanager
def signals_interrupt() -> Iterator[None]:
    previous = {sig: signal.signal(sig, _raise_interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
