"""mq-view live, end to end: mq-sitl's pair (2x real time, free ports), mq-gcs flying the Task 1
rectangle on the vehicle's telemetry port, mq-view joining as one more ground peer on the
vehicle's listening port, the page open in chromium, and mq-gcs status on that port too while
it flies: three ground tools at once, each receiving telemetry. Once landed, the page's control
panel (--control) injects and clears a fault and asks for a landing, and shows each ACK."""
import re
import subprocess
import sys
import time

import pytest

pytest.importorskip("aiohttp", reason="mq-view needs the 'view' extra (aiohttp)")
sync_api = pytest.importorskip("playwright.sync_api", reason="browser tests need the 'viewtest' extra")

from ground.sitl import SitlOptions, launch  # noqa: E402
from mqshared.mavlink_ids import LOOPBACK  # noqa: E402
from view_helpers import ROOT, ViewProcess, free_udp_port, launch_chromium  # noqa: E402
from short_scenario import short_scenario

pytestmark = [pytest.mark.e2e, pytest.mark.timeout(150)]
MISSION = "configs/missions/task1_rectangle.yaml"      # takeoff to 3 m, then north 4 m first
SPEEDUP = 2.0


def _at(samples: list[tuple[float, float]], t: float) -> float:
    """The page's pos-north at sim time ``t``, linear between the samples around it."""
    after = next(i for i, (ts, _) in enumerate(samples) if ts >= t)
    (t0, n0), (t1, n1) = samples[after - 1], samples[after]
    return n0 if t1 == t0 else n0 + (n1 - n0) * (t - t0) / (t1 - t0)


def _use_the_control_panel(page) -> list[str]:
    """Inject and clear a fault and ask for a landing through the page's panel; the ACKs it shows."""
    assert page.locator("#control").is_visible()
    page.fill("#ctl-motor", "3")
    page.fill("#ctl-loss", "0.3")
    page.click("button[data-cmd=fault_inject]")
    page.wait_for_function("document.querySelector('[data-testid=fault-3]').textContent === '0.30'",
                           timeout=10_000)
    page.click("button[data-cmd=fault_clear]")
    page.wait_for_function("document.querySelector('[data-testid=fault-3]').textContent === '0.00'",
                           timeout=10_000)
    page.click("button[data-cmd=land]")
    page.wait_for_function("document.querySelectorAll('[data-testid=acks] li').length >= 3", timeout=15_000)
    return list(reversed(page.locator("[data-testid=acks] li").all_text_contents()))


def test_the_page_follows_a_live_flight_while_mq_gcs_status_also_gets_telemetry():
    hil, gcs, listen = free_udp_port(), free_udp_port(), free_udp_port()
    opts = SitlOptions(speedup=SPEEDUP, gcs=f"{LOOPBACK}:{gcs}", hil=f"{LOOPBACK}:{hil}",
                       autopilot_args=("--gcs-listen", f"{LOOPBACK}:{listen}"))
    lines: list[str] = []
    pair = launch(opts, echo=lambda name, stream, line: lines.append(f"[{name}] {line}"))
    view = ViewProcess("--connect", f"udpout:{LOOPBACK}:{listen}", "--control")
    fly = None
    samples: list[tuple[float, float]] = []        # (sim-time, pos-north) as the page showed them
    try:
        with sync_api.sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page()
            page.goto(view.url)
            page.wait_for_function("document.querySelector('[data-testid=mode]').textContent !== '-'",
                                   timeout=20_000)
            fly = subprocess.Popen([sys.executable, "-m", "ground", "--connect", f"udpin:{LOOPBACK}:{gcs}",
                                    "fly", MISSION, "--timeout", "90"], cwd=ROOT, stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, text=True)
            status = None
            frames0, wall0 = int(page.get_by_test_id("frames").text_content()), time.monotonic()
            deadline = wall0 + 100.0
            while fly.poll() is None and time.monotonic() < deadline:
                shown = page.evaluate("['sim-time', 'pos-north'].map(id => "
                                      "document.querySelector(`[data-testid=${id}]`).textContent)")
                if "-" not in shown:
                    samples.append((float(shown[0]), float(shown[1])))
                if status is None and samples and samples[-1][1] > 1.0:      # on its way north
                    status = subprocess.Popen([sys.executable, "-m", "ground", "--connect",
                                               f"udpout:{LOOPBACK}:{listen}", "status", "--once"], cwd=ROOT,
                                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                time.sleep(0.1)
            frame_rate_hz = (int(page.get_by_test_id("frames").text_content()) - frames0) / (
                time.monotonic() - wall0)
            link = page.get_by_test_id("link").text_content()
            acks = _use_the_control_panel(page) if fly.poll() == 0 else []
            browser.close()
        fly_out = fly.communicate(timeout=10)[0] if fly.poll() is not None else "(still flying)"
    finally:
        if fly is not None and fly.poll() is None:
            fly.kill()
            fly.wait(5)
        view_code = view.stop()
        pair.stop()
    assert fly.returncode == 0, fly_out[-800:]
    assert view_code == 0, view.output[-5:]
    status_out, status_err = status.communicate(timeout=20) if status is not None else ("", "")
    norths = [n for _, n in samples]
    assert max(norths) > 3.5, norths                  # the rectangle's north side is at 4 m
    assert abs(norths[-1]) < 1.0, norths              # and it came back to land at home
    # mq-gcs status, another peer on the same port at the same time, saw the same vehicle there
    assert status is not None and status.returncode == 0, (status_out, status_err)
    match = re.search(r"sim t=([\d.]+) s\n.*position N (-?[\d.]+)", status_out)
    assert match, status_out
    status_t, status_north = float(match.group(1)), float(match.group(2))
    page_north = _at(samples, status_t)
    assert abs(status_north - page_north) < 0.3, (status_out, samples)
    assert frame_rate_hz >= 10.0, frame_rate_hz
    assert link == "link ok", link
    assert acks[0] == "fault_inject: ACCEPTED: motor 3 loss 0.3", acks
    assert acks[1] == "fault_clear: ACCEPTED: motor 3 healthy", acks
    assert acks[2].startswith("land: "), acks           # on the ground: ACCEPTED or refused, with the reason
    print(f"view e2e: page at {frame_rate_hz:.1f} frames/s, pos-north max {max(norths):.2f} m, "
          f"status N {status_north} at {status_t} s vs page {page_north:.2f}", file=sys.stderr)


SHORT_SCENARIO = short_scenario("view_short")


def test_mq_scenario_run_view_serves_the_runs_own_telemetry(tmp_path):
    import asyncio
    import json

    import aiohttp

    path = tmp_path / "s.yaml"
    path.write_text(SHORT_SCENARIO)
    run = subprocess.Popen([sys.executable, "-m", "ground.scenario_cli", "run", str(path), "--out",
                            str(tmp_path / "out"), "--no-figures", "--view", "--speedup", "1"],
                           cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        first = run.stdout.readline()
        assert "live view on http://127.0.0.1:" in first, first
        ws_url = first.split()[4].replace("http://", "ws://").replace("/?", "/ws?")

        async def watch() -> list[dict]:
            frames = []
            async with aiohttp.ClientSession() as session:
                async with session.ws_connect(ws_url) as ws:
                    async for msg in ws:
                        frame = json.loads(msg.data)
                        if frame["type"] == "frame":
                            frames.append(frame)
                        if frame.get("loss", [None] * 6)[3] == 0.2:
                            return frames
            return frames
        frames = asyncio.run(asyncio.wait_for(watch(), 30.0))
        rest = run.communicate(timeout=30)[0]
    finally:
        if run.poll() is None:
            run.kill()
            run.wait(5)
    assert run.returncode == 0, rest[-500:]
    live = [f for f in frames if f["armed"]]
    assert live and live[-1]["t"] >= 2.5 and live[-1]["loss"][3] == 0.2     # the fault at 0.5 + 2.0 s
    assert live[-1]["est"] is not None and live[-1]["rtf"] is not None
    assert "PASSED" in rest
