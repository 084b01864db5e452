"""mq-view without a browser: the frames a replay of Task 1 gives, the token, Host and Origin
guards of the page and the WebSocket (aiohttp's test client), control refused when off, and
a restarted sim shown as a new flight."""
import asyncio
import json
import threading
from pathlib import Path

import pytest

pytest.importorskip("aiohttp", reason="mq-view needs the 'view' extra (aiohttp)")

from aiohttp.test_utils import TestClient, TestServer  # noqa: E402

from ground.scenario import load_scenario  # noqa: E402
from ground.view import cli  # noqa: E402
from ground.view.frames import FRAME_VERSION, FrameBuilder  # noqa: E402
from ground.view.server import ViewServer  # noqa: E402
from ground.view.sources import ReplaySource  # noqa: E402
from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SYSTEM_ID, mavlink  # noqa: E402

TLOG = Path("tests/data/task1_view.tlog")
TOKEN = "t0k3n-for-tests"
FRAME_KEYS = {"v", "type", "seq", "flight", "t", "rtf", "link_s", "mode", "armed", "item", "est", "ref",
              "truth", "att", "att_sp", "att_truth", "w", "loss", "loss_t", "eff", "texts", "mission",
              "source", "ended", "error"}


def _motor5_fault_s() -> float:
    """Sim time of Task 1's motor-5 fault: the mission starts at start_at_s, the fault t_s later."""
    scn, _ = load_scenario("configs/scenarios/task1_rigid_ekf.yaml")
    (fault,) = [f for f in scn.faults if f.motor == 5]
    return scn.start_at_s + fault.t_s


@pytest.fixture(scope="module")
def replayed() -> ReplaySource:
    source = ReplaySource(str(TLOG), speed=0.0)      # as fast as it reads, in this thread
    source.begin()
    source.run()
    return source


def test_a_replayed_frame_has_the_documented_schema_and_the_flight(replayed):
    frame = replayed.frame()
    assert set(frame) == FRAME_KEYS
    assert frame["v"] == FRAME_VERSION and frame["type"] == "frame" and frame["source"] == "replay"
    assert frame["t"] > 40.0 and frame["mode"] and frame["armed"] in (True, False)
    assert frame["item"][1] == 11
    assert len(frame["w"]) == 6 and all(0.0 <= w <= 1.0 for w in frame["w"])
    assert len(frame["est"]) == len(frame["ref"]) == len(frame["truth"]) == 3
    # Task 1: beta1 = beta2 = 0.95 and beta5 = 0.5; the others never changed (unknown in this log)
    assert frame["loss"] == [0.95, 0.95, None, None, 0.5, None]
    assert frame["loss_t"][4] == pytest.approx(_motor5_fault_s(), abs=0.05)
    assert frame["eff"] == [None] * 6           # this vehicle sends no MOTn_EFF yet
    assert [4.0, 3.0] in frame["mission"] and [0.0, 3.0] in frame["mission"]
    assert any("motor 5 loss beta=0.5" in t[3] and t[2] == "notice" for t in frame["texts"])
    json.dumps(frame)                            # plain JSON


def test_later_frames_carry_only_new_texts(replayed):
    frame = replayed.frame()
    last_id = frame["texts"][-1][0]
    assert replayed.frame(texts_after=last_id)["texts"] == []
    assert replayed.frame(texts_after=last_id - 2)["texts"] == frame["texts"][-2:]


def _position(t_ms: int, north: float):
    msg = mavlink.MAVLink_local_position_ned_message(t_ms, north, 0.0, -1.0, 0.0, 0.0, 0.0)
    msg.pack(mavlink.MAVLink(None, srcSystem=SYSTEM_ID, srcComponent=AUTOPILOT_COMPONENT))
    return msg


def test_sim_time_going_back_is_a_new_flight_with_a_clean_picture():
    b = FrameBuilder()
    b.feed(_position(20_000, 3.0))
    first = b.frame(0.0, None)
    b.feed(_position(600, 0.5))                   # the sim restarted
    second = b.frame(0.0, None)
    assert (first["flight"], second["flight"]) == (1, 2)
    assert second["t"] == 0.6 and second["est"][0] == 0.5
    b.feed(_position(400, 0.4))                   # jitter below RESTART_S is not a restart
    assert b.frame(0.0, None)["flight"] == 2


# ---- HTTP and WebSocket ------------------------------------------------------------------

def _client_run(server: ViewServer, body):
    async def main():
        async with TestClient(TestServer(server.app())) as client:
            await body(client)
    asyncio.run(main())


def test_the_page_and_its_files_need_the_token(replayed):
    server = ViewServer(replayed, TOKEN)

    async def body(client):
        for path in ("/", "/static/app.js", "/static/style.css", "/ws"):
            assert (await client.get(path)).status == 403, path
            assert (await client.get(path, params={"token": "wrong"})).status == 403, path
        page = await client.get("/", params={"token": TOKEN})
        assert page.status == 200
        html = await page.text()
        assert f"static/app.js?token={TOKEN}" in html and 'data-testid="path"' in html
        js = await client.get("/static/app.js", params={"token": TOKEN})
        assert js.status == 200 and "FRAME_VERSION = 1" in await js.text()
        assert (await client.get("/static/secret.txt", params={"token": TOKEN})).status == 404
    _client_run(server, body)


def test_a_websocket_from_another_origin_or_host_is_refused(replayed):
    server = ViewServer(replayed, TOKEN)

    async def body(client):
        port = client.server.port
        server.port = port                        # as cli._serve sets it once bound
        evil = await client.get("/ws", params={"token": TOKEN}, headers={"Origin": "http://evil.example"})
        assert evil.status == 403
        rebound = await client.get("/", params={"token": TOKEN}, headers={"Host": f"evil.example:{port}"})
        assert rebound.status == 403              # DNS rebinding: our port, someone else's name
        ws = await client.ws_connect("/ws", params={"token": TOKEN},
                                     headers={"Origin": f"http://127.0.0.1:{port}"})
        hello = await ws.receive_json(timeout=5)
        assert hello["type"] == "hello" and hello["v"] == FRAME_VERSION and hello["control"] is False
        frame = await ws.receive_json(timeout=5)
        assert frame["type"] == "frame" and set(frame) == FRAME_KEYS
        await ws.send_str(json.dumps({"cmd": "arm"}))
        while (msg := await ws.receive_json(timeout=5))["type"] != "ack":
            pass
        assert msg == {"type": "ack", "cmd": "arm", "ok": False,
                       "text": "control is off (start mq-view with --control)"}
        await ws.close()
    _client_run(server, body)


class _FakeLive(ReplaySource):
    """A source that takes control requests and answers each from another thread, as LiveSource does."""

    def __init__(self):
        super().__init__(str(TLOG), speed=0.0)
        self.requests = []

    def submit(self, request, reply):
        self.requests.append(request)
        threading.Thread(target=reply, args=({"type": "ack", "cmd": request["cmd"], "ok": True,
                                              "text": "ACCEPTED"},)).start()


def test_with_control_on_a_request_reaches_the_source_and_its_ack_the_page():
    source = _FakeLive()
    server = ViewServer(source, TOKEN, control=True)

    async def body(client):
        ws = await client.ws_connect("/ws", params={"token": TOKEN})
        assert (await ws.receive_json(timeout=5))["control"] is True
        await ws.send_str(json.dumps({"cmd": "fault_inject", "motor": 5, "loss": 0.5}))
        await ws.send_str("not json")
        acks = []
        while len(acks) < 2:
            msg = await ws.receive_json(timeout=5)
            if msg["type"] == "ack":
                acks.append(msg)
        assert {"type": "ack", "cmd": None, "ok": False, "text": "bad request"} in acks
        assert {"type": "ack", "cmd": "fault_inject", "ok": True, "text": "ACCEPTED"} in acks
        await ws.close()
    _client_run(server, body)
    assert source.requests == [{"cmd": "fault_inject", "motor": 5, "loss": 0.5}]


def test_cli_bad_input_is_one_line_and_exit_2(capsys):
    assert cli.main(["--replay", "no/such.tlog"]) == 2
    assert cli.main(["--replay", str(TLOG), "--control"]) == 2
    assert cli.main(["--speed", "-1"]) == 2
    assert cli.main(["--connect", "bogus"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 4 and all(line.startswith("mq-view: ") for line in err), err


def test_the_vehicles_effectiveness_estimates_are_passed_on_when_sent():
    b = FrameBuilder()
    assert b.frame(None, None)["eff"] == [None] * 6
    msg = mavlink.MAVLink_named_value_float_message(1000, b"MOT5_EFF", 0.48)
    msg.pack(mavlink.MAVLink(None, srcSystem=SYSTEM_ID, srcComponent=AUTOPILOT_COMPONENT))
    b.feed(msg)
    assert b.frame(None, None)["eff"] == [None, None, None, None, 0.48, None]


def test_a_silent_vehicle_shows_its_link_age_and_the_rtf_is_sim_per_wall_second():
    from ground.view.sources import Source
    now = [100.0]
    source = Source(clock=lambda: now[0])
    assert source.frame()["link_s"] is None                  # no vehicle yet
    source.push(_position(10_000, 1.0))
    source.frame()
    now[0] += 1.0
    source.push(_position(12_000, 1.0))                      # 2 s of sim in 1 s of wall
    assert source.frame()["rtf"] == 2.0
    now[0] += 7.5                                            # then silence
    frame = source.frame()
    assert frame["link_s"] == 7.5 and frame["rtf"] is None   # nothing in the last 2 s to rate


def _item(seq: int, north_m: float, src_system: int):
    msg = mavlink.MAVLink_mission_item_int_message(
        SYSTEM_ID, AUTOPILOT_COMPONENT, seq, mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_CMD_NAV_WAYPOINT, 0, 1,
        0.0, 0.0, 0.0, 0.0, round(north_m * 1e4), 0, -2.0, mavlink.MAV_MISSION_TYPE_MISSION)
    msg.pack(mavlink.MAVLink(None, srcSystem=src_system, srcComponent=190))
    return msg


def _count(n: int, src_system: int):
    msg = mavlink.MAVLink_mission_count_message(SYSTEM_ID, AUTOPILOT_COMPONENT, n, mavlink.MAV_MISSION_TYPE_MISSION)
    msg.pack(mavlink.MAVLink(None, srcSystem=src_system, srcComponent=190))
    return msg


def test_a_ground_stations_new_upload_replaces_the_mission_shown():
    b = FrameBuilder()
    for msg in (_count(2, 255), _item(0, 1.0, 255), _item(1, 2.0, 255)):
        b.feed(msg)
    assert b.frame(None, None)["mission"] == [[1.0, 0.0], [2.0, 0.0]]
    for msg in (_count(1, 255), _item(0, 5.0, 255)):
        b.feed(msg)
    assert b.frame(None, None)["mission"] == [[5.0, 0.0]]


def _text(text: str):
    msg = mavlink.MAVLink_statustext_message(mavlink.MAV_SEVERITY_INFO, text.encode())
    msg.pack(mavlink.MAVLink(None, srcSystem=SYSTEM_ID, srcComponent=AUTOPILOT_COMPONENT))
    return msg


def test_the_server_sends_a_new_flights_texts_and_starts_its_history_anew():
    from ground.view.sources import Source
    source = Source()
    server = ViewServer(source, TOKEN)
    for msg in (_position(5_000, 1.0), _text("one"), _text("two"), _text("three")):
        source.push(msg)
    assert [t[3] for t in server.next_frame()["texts"]] == ["one", "two", "three"]
    assert server.next_frame()["texts"] == []
    source.push(_position(500, 0.0))                  # the sim restarted
    first = server.next_frame()
    source.push(_text("again"))
    second = server.next_frame()
    assert (first["flight"], first["texts"], second["flight"]) == (2, [], 2)
    assert [t[3] for t in second["texts"]] == ["again"] and [t[3] for t in server.texts] == ["again"]
    assert [row[0] for row in server.history] == [0.5]
