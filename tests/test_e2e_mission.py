"""End to end over loopback UDP: the real sim and autopilot processes, a pymavlink ground client.

The pair runs in lockstep as fast as it can (--speedup 0) on free ports, so
parallel runs do not collide. The client, written here from the MAVLink spec
(no ground/ code), waits for the vehicle, uploads a short mission (takeoff,
three waypoints, land), arms once the estimator is ready, starts the mission
with PX4's DO_SET_MODE AUTO.MISSION (what MAVSDK sends), and watches until the
vehicle has landed and disarmed. Every wait is bounded and names what it waits for.
"""
import math
import socket
import sys
import time

import pytest

from ground.sitl import SitlOptions, launch
from mqshared.mavlink_ids import (AUTOPILOT_COMPONENT, GCS_COMPONENT, GCS_SYSTEM_ID, LOOPBACK, SYSTEM_ID,
                                  mavlink)
from mqshared.udp_link import UdpLink

pytestmark = pytest.mark.e2e
ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
REL_ALT = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((LOOPBACK, 0))
        return s.getsockname()[1]


class Ground:
    """A minimal ground station: every message the vehicle sends, with the wall time it came."""

    def __init__(self):
        self.link = UdpLink(bind=(LOOPBACK, 0), peer=None, system_id=GCS_SYSTEM_ID,
                            component_id=GCS_COMPONENT)
        self.seen: list = []
        self.texts: list[str] = []
        self._next_heartbeat = 0.0

    @property
    def port(self) -> int:
        return self.link.local_address[1]

    def send(self, msg) -> None:
        self.link.send(msg)

    def wait(self, what: str, pred, timeout_s: float):
        """The first new message for which pred(msg) is true; fails naming ``what`` after timeout_s."""
        deadline = time.monotonic() + timeout_s
        while (left := deadline - time.monotonic()) > 0:
            if time.monotonic() >= self._next_heartbeat:     # 1 Hz, as a GCS does (GCS-loss failsafe)
                self._next_heartbeat = time.monotonic() + 1.0
                self.send(mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID,
                                                            0, 0, mavlink.MAV_STATE_ACTIVE, 3))
            for data, _ in self.link.recv_datagrams(min(left, 0.2)):
                for msg in self.link.parse(data):
                    if msg.get_srcComponent() != AUTOPILOT_COMPONENT:
                        continue
                    self.seen.append((time.monotonic(), msg))
                    if msg.get_type() == "STATUSTEXT":
                        self.texts.append(msg.text)
                    if pred(msg):
                        return msg
        pytest.fail(f"timed out after {timeout_s:g} s waiting for {what}; vehicle said: {self.texts[-5:]}")

    def command(self, command: int, *params, timeout_s: float = 2.0):
        p = [float(x) for x in params] + [0.0] * (7 - len(params))
        self.send(mavlink.MAVLink_command_long_message(SYSTEM_ID, AUTOPILOT_COMPONENT, command, 0, *p))
        return self.wait(f"COMMAND_ACK of {command}", lambda m: m.get_type() == "COMMAND_ACK"
                         and m.command == command, timeout_s).result

    def upload(self, items) -> int:
        self.send(mavlink.MAVLink_mission_count_message(SYSTEM_ID, AUTOPILOT_COMPONENT, len(items),
                                                        mavlink.MAV_MISSION_TYPE_MISSION))
        while True:
            msg = self.wait("MISSION_REQUEST_INT or MISSION_ACK",
                            lambda m: m.get_type() in ("MISSION_REQUEST_INT", "MISSION_ACK"), 3.0)
            if msg.get_type() == "MISSION_ACK":
                return msg.type
            self.send(items[msg.seq])


def mission(lat_e7: int, lon_e7: int):
    """Takeoff to 2 m, a 2 m x 2 m square corner by corner, land at home."""
    d_lat = round(2.0 / 111_320.0 * 1e7)
    d_lon = round(2.0 / (111_320.0 * math.cos(math.radians(lat_e7 * 1e-7))) * 1e7)
    corners = [(0, 0, 2.0, mavlink.MAV_CMD_NAV_TAKEOFF), (d_lat, 0, 2.0, mavlink.MAV_CMD_NAV_WAYPOINT),
               (d_lat, d_lon, 2.0, mavlink.MAV_CMD_NAV_WAYPOINT), (0, 0, 2.0, mavlink.MAV_CMD_NAV_WAYPOINT),
               (0, 0, 0.0, mavlink.MAV_CMD_NAV_LAND)]
    return [mavlink.MAVLink_mission_item_int_message(
        SYSTEM_ID, AUTOPILOT_COMPONENT, seq, REL_ALT, cmd, int(seq == 0), 1, 0.0, 0.0, 0.0, math.nan,
        lat_e7 + dn, lon_e7 + de, alt, mavlink.MAV_MISSION_TYPE_MISSION)
        for seq, (dn, de, alt, cmd) in enumerate(corners)]


@pytest.mark.timeout(90)
def test_a_mission_flies_end_to_end_in_lockstep():
    ground = Ground()
    hil, listen = free_udp_port(), free_udp_port()
    opts = SitlOptions(speedup=0.0, noise="on", seed=3, gcs=f"{LOOPBACK}:{ground.port}", hil=f"{LOOPBACK}:{hil}",
                       autopilot_args=("--gcs-listen", f"{LOOPBACK}:{listen}"))
    lines: list[str] = []
    pair = launch(opts, echo=lambda name, stream, line: lines.append(f"[{name}] {line}"))
    try:
        ground.wait("HEARTBEAT from the autopilot", lambda m: m.get_type() == "HEARTBEAT", 10.0)
        home = ground.wait("HOME_POSITION", lambda m: m.get_type() == "HOME_POSITION", 15.0)
        items = mission(home.latitude, home.longitude)
        assert ground.upload(items) == mavlink.MAV_MISSION_ACCEPTED
        deadline = time.monotonic() + 15.0
        while ground.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) != mavlink.MAV_RESULT_ACCEPTED:
            assert time.monotonic() < deadline, f"arming refused for 15 s: {ground.texts[-3:]}"
            time.sleep(0.2)
        start = ground.wait("ATTITUDE (sim time)", lambda m: m.get_type() == "ATTITUDE", 2.0)
        wall0, sim0_ms = time.monotonic(), start.time_boot_ms
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | ARMED
        assert ground.command(mavlink.MAV_CMD_DO_SET_MODE, base, 4, 4) == mavlink.MAV_RESULT_ACCEPTED
        ground.wait("takeoff (EXTENDED_SYS_STATE in air)", lambda m: m.get_type() == "EXTENDED_SYS_STATE"
                    and m.landed_state == mavlink.MAV_LANDED_STATE_IN_AIR, 15.0)
        ground.wait("disarm after landing", lambda m: m.get_type() == "HEARTBEAT" and not m.base_mode & ARMED,
                    40.0)
        wall_s = time.monotonic() - wall0
        end = ground.wait("ATTITUDE after landing", lambda m: m.get_type() == "ATTITUDE", 2.0)
        sim_s = (end.time_boot_ms - sim0_ms) * 1e-3
    finally:
        exits = pair.stop()
        ground.link.close()
    reached = [m.seq for _, m in ground.seen if m.get_type() == "MISSION_ITEM_REACHED"]
    assert reached == [0, 1, 2, 3, 4], lines[-10:]
    landed = [m.landed_state for _, m in ground.seen if m.get_type() == "EXTENDED_SYS_STATE"]
    assert landed[-1] == mavlink.MAV_LANDED_STATE_ON_GROUND
    assert any("Mission complete" in t for t in ground.texts)
    assert not any("GCS" in t for t in ground.texts), ground.texts
    # How much faster than real time is bench/pair.py's figure: a loaded machine makes any
    # wall-time floor here a flake. The flight itself must have taken its sim time.
    assert sim_s > 15.0, f"sim {sim_s:.1f} s in {wall_s:.1f} s wall"
    assert [e.returncode for e in exits] == [0, 0], [e.describe() for e in exits]
    print(f"e2e: {sim_s:.1f} s of sim time in {wall_s:.1f} s wall ({sim_s / wall_s:.1f}x)", file=sys.stderr)
