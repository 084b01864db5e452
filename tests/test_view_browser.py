"""mq-view in a real browser (Debian's chromium through Playwright), driven by a replay of a
real Task 1 flight (tests/data/task1_view.tlog, see tests/data/make_view_tlog.py) at 4x.

The replay starts when the page connects, and a MutationObserver installed before the page's
own script records every change of fault-5 with the sim time shown beside it, so what is
asserted does not depend on how fast this machine is."""
import urllib.error
import urllib.request

import pytest

pytest.importorskip("aiohttp", reason="mq-view needs the 'view' extra (aiohttp)")
sync_api = pytest.importorskip("playwright.sync_api", reason="browser tests need the 'viewtest' extra")

from ground.scenario import load_scenario  # noqa: E402
from view_helpers import ViewProcess, launch_chromium  # noqa: E402

pytestmark = pytest.mark.timeout(120)
TLOG = "tests/data/task1_view.tlog"
SPEED = 4.0
FRAME_RATE_HZ = 20.0
VIEWPORT = {"width": 1500, "height": 1000}
WATCH_FAULT5 = """
window.__fault5 = [];
document.addEventListener("DOMContentLoaded", () => {
  const cell = document.querySelector('[data-testid="fault-5"]');
  const t = document.querySelector('[data-testid="sim-time"]');
  new MutationObserver(() => window.__fault5.push([t.textContent, cell.textContent, cell.dataset.since]))
    .observe(cell, {childList: true, characterData: true, subtree: true});
});
"""


@pytest.fixture(scope="module")
def view():
    proc = ViewProcess("--replay", TLOG, "--speed", str(SPEED), "--rate", str(FRAME_RATE_HZ))
    yield proc
    assert proc.stop() == 0, proc.output[-5:]


@pytest.fixture(scope="module")
def chromium():
    """One Playwright (its sync API allows one at a time in a thread) and one chromium for the module."""
    with sync_api.sync_playwright() as pw:
        browser = launch_chromium(pw)
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def page(chromium, view):
    pg = chromium.new_page(viewport=VIEWPORT)
    errors: list[str] = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.add_init_script(WATCH_FAULT5)
    pg.goto(view.url)
    yield pg
    pg.close()
    assert errors == [], errors


def _text(page, testid: str) -> str:
    return page.get_by_test_id(testid).text_content()


def test_the_frame_counter_rises(page):
    page.wait_for_function("Number(document.querySelector('[data-testid=frames]').textContent) > 5")
    first = int(_text(page, "frames"))
    page.wait_for_function(f"Number(document.querySelector('[data-testid=frames]').textContent) > {first + 5}",
                           timeout=5000)
    assert _text(page, "mode") not in ("", "-")


def test_the_motor5_fault_of_task1_appears_at_its_sim_time(page):
    scn, _ = load_scenario("configs/scenarios/task1_rigid_ekf.yaml")
    (fault,) = [f for f in scn.faults if f.motor == 5]
    fault_s = scn.start_at_s + fault.t_s                      # 3 + 15 = 18 s of sim time
    page.wait_for_function("document.querySelector('[data-testid=fault-5]').textContent === '0.50'",
                           timeout=60_000)
    changes = page.evaluate("window.__fault5")
    shown = [(float(t), since) for t, text, since in changes if text == "0.50"]
    assert shown, changes
    t_shown, since = shown[0]
    assert float(since) == pytest.approx(fault_s, abs=0.05)   # the sim time the change was seen
    # shown with the first frames at or after it (a frame is 1/20 s wall = 0.2 s of sim at 4x;
    # 1 s of sim leaves room for a busy machine)
    assert fault_s <= t_shown < fault_s + 1.0, changes
    assert all(text == "-" for _, text, _ in changes[:changes.index(next(c for c in changes if c[1] == "0.50"))])
    assert page.get_by_test_id("fault-5").get_attribute("class") == "faulty"
    assert _text(page, "fault-3") == "-" and _text(page, "eff-5") == "-"


def test_the_statustext_log_shows_the_sims_fault_notice(page):
    log = page.get_by_test_id("statustext")
    log.get_by_text("motor 5 loss beta=0.5").wait_for(timeout=30_000)
    assert "NOTICE" in log.get_by_text("motor 5 loss beta=0.5").text_content()
    assert log.get_by_text("Taking off").count() == 1


def test_the_path_is_drawn_and_positions_shown(page):
    page.wait_for_function("Number(document.querySelector('[data-testid=sim-time]').textContent) > 10")
    inked = page.evaluate("""() => {
        const c = document.querySelector('[data-testid=path]');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++;
        return n; }""")
    assert inked > 2000, inked
    assert -1.0 < float(_text(page, "pos-north")) < 5.0
    assert float(_text(page, "alt")) > 1.0                    # flying the rectangle at 3 m
    assert all(0.0 <= float(_text(page, f"motor-{m}")) <= 1.0 for m in range(1, 7))


def test_a_dropped_websocket_reconnects(page):
    frames = int(_text(page, "frames"))
    page.evaluate("socket.close()")
    page.wait_for_function(f"Number(document.querySelector('[data-testid=frames]').textContent) > {frames + 10}",
                           timeout=10_000)
    assert _text(page, "flight") == "1"                        # the same flight, not a new one


def test_the_screenshot_is_the_whole_page_and_not_blank(page, tmp_path):
    plt = pytest.importorskip("matplotlib.pyplot")
    page.wait_for_function("Number(document.querySelector('[data-testid=sim-time]').textContent) > 25",
                           timeout=60_000)
    path = tmp_path / "view.png"
    page.screenshot(path=str(path))
    assert path.stat().st_size > 30_000
    img = plt.imread(str(path))
    assert img.shape[:2] == (VIEWPORT["height"], VIEWPORT["width"])
    rgb = img[..., :3]
    assert rgb.std() > 0.1                                    # not one colour
    assert (rgb.sum(axis=2) < 1.5).mean() > 0.01              # some dark ink: text and lines


def test_requests_without_the_token_are_refused(view):
    for url in (view.base, view.base + "static/app.js", view.base + "?token=wrong"):
        with pytest.raises(urllib.error.HTTPError) as err:
            urllib.request.urlopen(url, timeout=5)
        assert err.value.code == 403, url
    with urllib.request.urlopen(view.url, timeout=5) as ok:
        assert ok.status == 200


def test_a_vehicle_that_goes_silent_shows_no_link_and_its_age(chromium):
    import socket

    from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SYSTEM_ID, mavlink
    from view_helpers import free_udp_port

    port = free_udp_port()
    live = ViewProcess("--connect", f"udpin:127.0.0.1:{port}")
    try:
        pg = chromium.new_page()
        pg.goto(live.url)
        pg.get_by_test_id("link").filter(has_text="no link yet").wait_for(timeout=10_000)
        packer = mavlink.MAVLink(None, srcSystem=SYSTEM_ID, srcComponent=AUTOPILOT_COMPONENT)
        beat = mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_HEXAROTOR, mavlink.MAV_AUTOPILOT_GENERIC,
                                                 0, 0, mavlink.MAV_STATE_STANDBY, 3).pack(packer)
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.sendto(beat, ("127.0.0.1", port))          # one HEARTBEAT, then silence
        pg.get_by_test_id("armed").filter(has_text="disarmed").wait_for(timeout=10_000)
        pg.get_by_test_id("link").filter(has_text="no link, 3 s").wait_for(timeout=10_000)
        pg.close()
    finally:
        assert live.stop() == 0, live.output[-5:]


def test_a_restarted_sim_in_the_log_shows_as_a_new_flight(chromium, tmp_path):
    from ground.tlog import TlogReader, TlogWriter

    records = list(TlogReader(TLOG))
    two = tmp_path / "two_flights.tlog"
    with TlogWriter(two) as out:                       # 10 s of a first flight, then the sim starts again
        for stamp, msg in records[:3000] + records:
            out.write(msg.get_msgbuf(), stamp)
    replay = ViewProcess("--replay", str(two), "--speed", "20")
    try:
        pg = chromium.new_page()
        pg.goto(replay.url)
        pg.get_by_test_id("flight").filter(has_text="2").wait_for(timeout=20_000)
        log = pg.get_by_test_id("statustext")
        log.get_by_text("Taking off").wait_for(timeout=10_000)
        assert log.get_by_text("Taking off").count() == 1     # the first flight's log was cleared
        pg.close()
    finally:
        assert replay.stop() == 0, replay.output[-5:]
