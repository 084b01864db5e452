"""mq-view's picture of one flight: decoded MAVLink in, compact versioned JSON frames out (pure).

Owns: the FlightState fed every received message, and the frame it renders on demand
(schema FRAME_VERSION, documented in docs/ground-tools.md "mq-view"):
- positions local NED metres: ``est`` LOCAL_POSITION_NED, ``ref`` POSITION_TARGET_LOCAL_NED,
  ``truth`` the sim's HIL_STATE_QUATERNION placed around its first sample (as ground/flightlog.py);
- attitude degrees: ATTITUDE (estimate), ATTITUDE_TARGET (setpoint), truth from the sim;
- rotors W/W_max from SERVO_OUTPUT_RAW (1000-2000 us);
- the faults in force: the sim's SIM_MOTn_LOSS PARAM_VALUEs, with the sim time each value was
  first seen; the vehicle's estimates: NAMED_VALUE_FLOAT MOT1_EFF..MOT6_EFF (None when not sent);
- mode/armed (HEARTBEAT), item i of N (MISSION_CURRENT), mission items (MISSION_ITEM_INT, from
  the vehicle or from a ground station's upload), STATUSTEXTs with their severity.
Time: sim time from the messages' time_boot_ms / time_usec. Sim time falling back by more
than RESTART_S means the sim restarted: a new flight (``flight`` + 1, state cleared).
Wall time (link age, real-time factor) is passed in by the caller.

Must not: do I/O, read clocks or import pymavlink directly (the dialect comes from mqshared).
"""
from __future__ import annotations

import math

from ground import modes
from ground.statustext import TextAssembler
from mqshared.geo import GeoOrigin
from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SIM_COMPONENT, SYSTEM_ID, mavlink
from mqshared.names import MOTOR_EFF_NAME, MOTOR_LOSS_PARAM
from mqshared.param_protocol import decode_param_id
from mqshared.rotations import euler_from_quat

FRAME_VERSION = 1
MOTORS = range(1, 7)
RESTART_S = 1.0                   # sim time going back by more than this starts a new flight
TEXT_KEEP = 200                   # STATUSTEXTs kept for a page that (re)connects
_LOSS = MOTOR_LOSS_PARAM
_EFF = MOTOR_EFF_NAME
_SEVERITY = {e: entry.name.removeprefix("MAV_SEVERITY_").lower()
             for e, entry in mavlink.enums["MAV_SEVERITY"].items() if entry.name.startswith("MAV_SEVERITY_")}
_LOCAL_FRAMES = {mavlink.MAV_FRAME_LOCAL_NED}
_GLOBAL_FRAMES = {mavlink.MAV_FRAME_GLOBAL_INT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                  mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT}
_NAV_COMMANDS = {mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_CMD_NAV_TAKEOFF, mavlink.MAV_CMD_NAV_LAND}


def _is_mission(msg) -> bool:
    return getattr(msg, "mission_type", mavlink.MAV_MISSION_TYPE_MISSION) == mavlink.MAV_MISSION_TYPE_MISSION


def _r(v: float | None, digits: int = 3):
    return None if v is None or not math.isfinite(v) else round(v, digits)


def _vec(v, digits: int = 3):
    return None if v is None else [_r(x, digits) for x in v]


class FlightState:
    """Everything the page shows, kept up to date from the messages of one flight."""

    def __init__(self, flight: int = 1) -> None:
        self.flight = flight
        self.sim_time_s: float | None = None
        self.heartbeat = None
        self.est_ned = self.ref_ned = self.truth_ned = None
        self.att_deg = self.att_sp_deg = self.truth_att_deg = None
        self.rotors: list[float] | None = None
        self.losses: dict[int, float] = {}
        self.loss_since_s: dict[int, float | None] = {}
        self.effs: dict[int, float] = {}
        self.progress: tuple[int, int] | None = None
        self.items: dict[int, object] = {}          # seq -> MISSION_ITEM_INT
        self.home: GeoOrigin | None = None
        self.texts: list[tuple[int, float | None, str, str]] = []   # (id, sim t, severity, text)
        self.text_count = 0
        self._truth_origin: GeoOrigin | None = None
        self._assembler = TextAssembler()


class FrameBuilder:
    """Feed messages in order (``feed``); ask for a frame whenever the page is due one (``frame``)."""

    def __init__(self) -> None:
        self.state = FlightState()
        self.seq = 0

    # ---- input ----------------------------------------------------------------------
    def feed(self, msg) -> None:
        kind = msg.get_type()
        if msg.get_srcSystem() != SYSTEM_ID:
            if kind in ("MISSION_COUNT", "MISSION_ITEM_INT"):    # a ground station uploading the mission
                getattr(self, f"_on_{kind.lower()}")(msg, None)
            return
        comp = msg.get_srcComponent()
        if comp not in (AUTOPILOT_COMPONENT, SIM_COMPONENT):
            return
        self._clock(msg, comp)
        handler = getattr(self, f"_on_{kind.lower()}", None)
        if handler is not None:
            handler(msg, comp)

    def _clock(self, msg, comp: int) -> None:
        if hasattr(msg, "time_boot_ms"):
            t = msg.time_boot_ms * 1e-3
        elif comp == SIM_COMPONENT and msg.get_type() == "HIL_STATE_QUATERNION":
            t = msg.time_usec * 1e-6
        else:
            return
        s = self.state
        if s.sim_time_s is not None and t < s.sim_time_s - RESTART_S:
            self.state = s = FlightState(s.flight + 1)      # the sim restarted: a new flight
        s.sim_time_s = t if s.sim_time_s is None else max(s.sim_time_s, t)

    def _on_heartbeat(self, msg, comp) -> None:
        if comp == AUTOPILOT_COMPONENT:
            self.state.heartbeat = msg

    def _on_local_position_ned(self, msg, comp) -> None:
        self.state.est_ned = (msg.x, msg.y, msg.z)

    def _on_position_target_local_ned(self, msg, comp) -> None:
        self.state.ref_ned = (msg.x, msg.y, msg.z)

    def _on_attitude(self, msg, comp) -> None:
        self.state.att_deg = tuple(math.degrees(a) for a in (msg.roll, msg.pitch, msg.yaw))

    def _on_attitude_target(self, msg, comp) -> None:
        q = tuple(float(v) for v in msg.q)
        if all(math.isfinite(v) for v in q) and any(q):
            self.state.att_sp_deg = tuple(math.degrees(a) for a in euler_from_quat(q))

    def _on_hil_state_quaternion(self, msg, comp) -> None:
        if comp != SIM_COMPONENT:
            return
        s = self.state
        lat, lon, alt = msg.lat * 1e-7, msg.lon * 1e-7, msg.alt * 1e-3
        if s._truth_origin is None:
            s._truth_origin = GeoOrigin(lat, lon, alt)
        s.truth_ned = s._truth_origin.to_ned(lat, lon, alt)
        q = tuple(float(v) for v in msg.attitude_quaternion)
        s.truth_att_deg = tuple(math.degrees(a) for a in euler_from_quat(q))

    def _on_servo_output_raw(self, msg, comp) -> None:
        raw = (getattr(msg, f"servo{i}_raw") for i in MOTORS)
        self.state.rotors = [min(max((r - 1000) / 1000.0, 0.0), 1.0) for r in raw]

    def _on_param_value(self, msg, comp) -> None:
        match = _LOSS.match(decode_param_id(msg.param_id))
        if comp != SIM_COMPONENT or not match:
            return
        s, motor, beta = self.state, int(match.group(1)), float(msg.param_value)
        if s.losses.get(motor) != beta:
            s.losses[motor] = beta
            s.loss_since_s[motor] = s.sim_time_s

    def _on_named_value_float(self, msg, comp) -> None:
        match = _EFF.match(decode_param_id(msg.name))
        if match and comp == AUTOPILOT_COMPONENT:
            self.state.effs[int(match.group(1))] = float(msg.value)

    def _on_mission_current(self, msg, comp) -> None:
        self.state.progress = (msg.seq, msg.total)

    def _on_mission_count(self, msg, comp) -> None:
        if _is_mission(msg):
            self.state.items = {}

    def _on_mission_item_int(self, msg, comp) -> None:
        if _is_mission(msg):
            self.state.items[msg.seq] = msg

    def set_mission(self, items) -> None:
        """The mission as downloaded (ground/missions_format.MissionItem: the MISSION_ITEM_INT fields)."""
        self.state.items = {it.seq: it for it in items}

    def _on_home_position(self, msg, comp) -> None:
        self.state.home = GeoOrigin(msg.latitude * 1e-7, msg.longitude * 1e-7, msg.altitude * 1e-3)

    def _on_statustext(self, msg, comp) -> None:
        text = self.state._assembler.feed(msg)
        if text is None:
            return
        s = self.state
        s.text_count += 1
        s.texts.append((s.text_count, s.sim_time_s, _SEVERITY.get(msg.severity, str(msg.severity)), text))
        del s.texts[:-TEXT_KEEP]

    # ---- output ---------------------------------------------------------------------
    def mission_ne(self) -> list[list[float]]:
        """The mission's navigation points, north/east metres, in order (global ones need HOME_POSITION)."""
        points = []
        for seq in sorted(self.state.items):
            it = self.state.items[seq]
            if it.command not in _NAV_COMMANDS:
                continue
            if it.frame in _LOCAL_FRAMES:
                points.append([_r(it.x * 1e-4), _r(it.y * 1e-4)])
            elif it.frame in _GLOBAL_FRAMES and self.state.home is not None and (it.x or it.y):
                n, e, _ = self.state.home.to_ned(it.x * 1e-7, it.y * 1e-7, self.state.home.alt_m)
                points.append([_r(n), _r(e)])
        return points

    def frame(self, link_age_s: float | None, rtf: float | None, texts_after: int = 0) -> dict:
        """The page's frame now; ``texts_after``: the last STATUSTEXT id the page already has."""
        s = self.state
        self.seq += 1
        hb = s.heartbeat
        return {
            "v": FRAME_VERSION, "type": "frame", "seq": self.seq, "flight": s.flight,
            "t": _r(s.sim_time_s), "rtf": _r(rtf, 2), "link_s": _r(link_age_s, 1),
            "mode": None if hb is None else modes.name(hb.base_mode, hb.custom_mode),
            "armed": None if hb is None else modes.is_armed(hb.base_mode),
            "item": None if s.progress is None or s.progress[1] in (0, 0xFFFF) else list(s.progress),
            "est": _vec(s.est_ned), "ref": _vec(s.ref_ned), "truth": _vec(s.truth_ned),
            "att": _vec(s.att_deg, 2), "att_sp": _vec(s.att_sp_deg, 2), "att_truth": _vec(s.truth_att_deg, 2),
            "w": _vec(s.rotors),
            "loss": [_r(s.losses.get(m)) for m in MOTORS],
            "loss_t": [_r(s.loss_since_s.get(m)) for m in MOTORS],
            "eff": [_r(s.effs.get(m)) for m in MOTORS],
            "texts": [list(t) for t in s.texts if t[0] > texts_after],
            "mission": self.mission_ne(),
        }
