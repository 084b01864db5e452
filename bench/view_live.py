"""Benchmark (not a test): mq-view live at 1x real time - the page's update rate and the server's CPU.

Starts mq-sitl's pair at speedup 1 on free ports, flies the Task 1 rectangle with mq-gcs
(`fly`, on the vehicle's telemetry port), and runs mq-view as one more ground peer on the
vehicle's listening port with the page open in Debian's chromium. Over WINDOW_S wall seconds
of flight it counts the frames the page drew (its frame counter) and reads the mq-view
process's CPU time (utime + stime from /proc/PID/stat) - the server only, not the browser.
LAST line: ``view_cpu_pct=<% of one core> page_hz=<frames per wall second>``.

    python bench/view_live.py [--window 20]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from playwright.sync_api import sync_playwright  # noqa: E402

from ground.sitl import SitlOptions, launch  # noqa: E402
from mqshared.mavlink_ids import LOOPBACK  # noqa: E402
from view_helpers import CHROMIUM, ViewProcess, free_udp_port, launch_chromium  # noqa: E402


def cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")     # utime + stime


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--window", type=float, default=20.0, help="wall seconds measured (default 20)")
    args = p.parse_args()
    if not CHROMIUM.exists():
        sys.exit(f"view_live: {CHROMIUM} is missing (apt-get install chromium)")
    hil, gcs, listen = free_udp_port(), free_udp_port(), free_udp_port()
    opts = SitlOptions(speedup=1.0, gcs=f"{LOOPBACK}:{gcs}", hil=f"{LOOPBACK}:{hil}",
                       autopilot_args=("--gcs-listen", f"{LOOPBACK}:{listen}"))
    pair = launch(opts, echo=None)
    view = ViewProcess("--connect", f"udpout:{LOOPBACK}:{listen}")
    fly = None
    try:
        with sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page()
            page.goto(view.url)
            page.wait_for_function("document.querySelector('[data-testid=mode]').textContent !== '-'",
                                   timeout=20_000)
            fly = subprocess.Popen([sys.executable, "-m", "ground", "--connect", f"udpin:{LOOPBACK}:{gcs}",
                                    "fly", "configs/missions/task1_rectangle.yaml"], cwd=ROOT,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            page.wait_for_function("document.querySelector('[data-testid=armed]').textContent === 'ARMED'",
                                   timeout=30_000)
            frames0, cpu0, wall0 = int(page.get_by_test_id("frames").text_content()), cpu_s(view.proc.pid), \
                time.monotonic()
            sim0 = float(page.get_by_test_id("sim-time").text_content())
            time.sleep(args.window)
            frames1, cpu1, wall1 = int(page.get_by_test_id("frames").text_content()), cpu_s(view.proc.pid), \
                time.monotonic()
            sim1 = float(page.get_by_test_id("sim-time").text_content())
            rtf = page.get_by_test_id("rtf").text_content()
            browser.close()
    finally:
        if fly is not None:
            fly.kill()
            fly.wait(5)
        view.stop()
        pair.stop()
    wall = wall1 - wall0
    print(f"window {wall:.1f} s wall, {sim1 - sim0:.1f} s sim (page RTF {rtf}); frames {frames1 - frames0}; "
          f"mq-view CPU {cpu1 - cpu0:.2f} s")
    print(f"view_cpu_pct={100.0 * (cpu1 - cpu0) / wall:.1f} page_hz={(frames1 - frames0) / wall:.1f}")


if __name__ == "__main__":
    main()
