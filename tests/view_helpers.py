"""Shared by the mq-view tests: run mq-view as its own process and open Debian's chromium."""
import queue
import socket
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ViewProcess:
    """``python -m ground.view ARGS`` on a free port; ``url`` is the one it printed."""

    def __init__(self, *args: str, start_timeout_s: float = 15.0):
        self.proc = subprocess.Popen([sys.executable, "-m", "ground.view", "--port", "0", *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1,
                                     cwd=ROOT)
        self.lines: queue.Queue = queue.Queue()
        self.output: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()
        self.url = self._wait_url(start_timeout_s)

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.output.append(line.rstrip("\n"))
            self.lines.put(line)

    def _wait_url(self, timeout_s: float) -> str:
        try:
            while True:
                line = self.lines.get(timeout=timeout_s)
                if "serving" in line and "http://" in line:
                    return line.split()[-1]
        except queue.Empty:
            self.stop()
            pytest.fail(f"mq-view printed no URL within {timeout_s:g} s: {self.output[-5:]}")

    @property
    def base(self) -> str:
        return self.url.split("?", 1)[0]

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5.0)
        return self.proc.returncode


def launch_chromium(playwright):
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is missing (apt-get install chromium): no browser to test the page in")
    return playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
