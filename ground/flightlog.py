"""Decoded MAVLink messages -> time series of one flight, on SIM time (pure).

Owns: pulling out of a message sequence (a tlog, in record order) what the report
and the figures need, with frame and unit in every name:

- truth: the sim's HIL_STATE_QUATERNION (system 1, component SIM_COMPONENT),
  in NED around its first sample, the vehicle's true start point (mqshared/geo.py;
  see finish() for why not HOME_POSITION), Euler ZYX from q_WB (mqshared/rotations.py);
- reference: POSITION_TARGET_LOCAL_NED (the navigator's setpoint) and its yaw;
- estimate: LOCAL_POSITION_NED (the vehicle's position estimate, NED about its own
  origin; HOME_POSITION gives a point in both forms, geodetic and local x, y, z);
- rotors: SERVO_OUTPUT_RAW 1000-2000 us -> W/W_max;
  virtual controls: NAMED_VALUE_FLOAT "U1".."U4" (N, N m); the rotor-effectiveness
  estimate: NAMED_VALUE_FLOAT "MOT1_EFF".."MOT6_EFF" (k_i = 1 - beta_i, issue 10);
- modes from the autopilot's HEARTBEAT, the sim's SIM_MOTn_LOSS PARAM_VALUEs,
  fault COMMAND_ACKs and STATUSTEXTs as timed events.

Time: every sample carries its own sim-time stamp (time_usec / time_boot_ms).
Messages without one (HEARTBEAT, PARAM_VALUE, COMMAND_ACK, STATUSTEXT) get the
latest sim time seen before them in the log (to within one telemetry period).
One flight per log: sim time must not restart inside it.

Mission start (the IAE window's default t0): the first autopilot HEARTBEAT that
is armed and in AUTO.MISSION; because HEARTBEAT comes at 1 Hz, the time is
refined to the last accepted COMMAND_ACK of a mode/arm/mission-start command
seen since the previous HEARTBEAT (what actually started the mission).

Must not: read files or sockets (ground/tlog.py reads), or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ground import modes
from ground.statustext import TextAssembler
from mqshared.geo import GeoOrigin
from mqshared.hil_codec import FrameHeader
from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SIM_COMPONENT, SYSTEM_ID, mavlink
from mqshared.names import MOTOR_EFF_NAME, MOTOR_LOSS_PARAM
from mqshared.param_protocol import decode_param_id
from mqshared.rotations import euler_from_quat

_LOSS_PARAM = MOTOR_LOSS_PARAM
_EFF_NAME = MOTOR_EFF_NAME
_STARTERS = {mavlink.MAV_CMD_MISSION_START, mavlink.MAV_CMD_DO_SET_MODE,
             mavlink.MAV_CMD_COMPONENT_ARM_DISARM, mavlink.MAV_CMD_DO_SET_STANDARD_MODE}


def _empty(width: int) -> np.ndarray:
    return np.zeros((0, width))


@dataclass
class FlightLog:
    """One flight's series; arrays are sorted by time, duplicate stamps removed."""

    truth_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    truth_p_W_m: np.ndarray = field(default_factory=lambda: _empty(3))
    truth_euler_rad: np.ndarray = field(default_factory=lambda: _empty(3))
    ref_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ref_p_W_m: np.ndarray = field(default_factory=lambda: _empty(3))
    ref_yaw_rad: np.ndarray = field(default_factory=lambda: np.zeros(0))
    est_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    est_p_W_m: np.ndarray = field(default_factory=lambda: _empty(3))   # about the vehicle's origin
    # The true start in the vehicle's local frame (HOME_POSITION's point and its x, y, z),
    # None without either.
    start_in_home_m: tuple[float, float, float] | None = None
    rotor_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rotor_norm: np.ndarray = field(default_factory=lambda: _empty(6))
    u_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    u: np.ndarray = field(default_factory=lambda: _empty(4))   # U1 N, U2..U4 N m; NaN = not sent
    eff_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    eff: np.ndarray = field(default_factory=lambda: _empty(6))  # estimated k_1..k_6; NaN = not sent
    home: GeoOrigin | None = None
    lost_frames: int = 0             # the vehicle's frames missing from the recording (sequence gaps)
    mission_start_s: float | None = None
    modes: list = field(default_factory=list)          # (t_s, mode name, armed)
    losses: list = field(default_factory=list)         # (t_s, motor 1..6, beta) from the sim
    events: list = field(default_factory=list)         # (t_s, text)
    items_reached: list = field(default_factory=list)  # (t_s, seq)
    notes: list = field(default_factory=list)          # what was odd about the log


def _sorted(t: list, rows: list, width: int) -> tuple[np.ndarray, np.ndarray]:
    if not t:
        return np.zeros(0), _empty(width)
    ta = np.asarray(t, dtype=float)
    va = np.asarray(rows, dtype=float).reshape(len(t), width)
    order = np.argsort(ta, kind="stable")
    ta, va = ta[order], va[order]
    keep = np.append(ta[1:] != ta[:-1], True)     # the last of equal stamps wins
    return ta[keep], va[keep]


class _Extractor:
    def __init__(self) -> None:
        self.clock_s: float | None = None
        self.truth: list = []          # (t, lat_deg, lon_deg, alt_m, euler)
        self.ref_t, self.ref = [], []
        self.est_t, self.est = [], []
        self.rotor_t, self.rotor = [], []
        self.u_rows: dict[float, list] = {}
        self.eff_rows: dict[float, list] = {}
        self.homes: list[GeoOrigin] = []
        self.home_local: list[tuple[float, float, float]] = []     # HOME_POSITION x, y, z
        self.log = FlightLog()
        self._starter_ack_s: float | None = None
        self._assembler = TextAssembler()
        self._last_seq: int | None = None

    def _tick(self, t_s: float) -> None:
        self.clock_s = t_s if self.clock_s is None else max(self.clock_s, t_s)

    def feed(self, msg) -> None:
        if type(msg) is FrameHeader:              # a frame the reader did not build: order only
            if msg.src_system == SYSTEM_ID and msg.src_component == AUTOPILOT_COMPONENT:
                self._count(msg.seq)
            return
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        if src[0] != SYSTEM_ID:
            return
        if src[1] == AUTOPILOT_COMPONENT:
            self._count(msg.get_seq())
        handler = getattr(self, "_on_" + msg.get_type().lower(), None)
        if handler is not None:
            handler(msg, src)

    def _count(self, seq: int) -> None:
        # The vehicle numbers its ground-link frames 0..255 in turn: a gap is a frame the
        # recording lost (the sim's forwarded frames are decimated, so only these count).
        if self._last_seq is not None:
            self.log.lost_frames += (seq - self._last_seq - 1) % 256
        self._last_seq = seq

    def _now(self) -> float:
        return self.clock_s if self.clock_s is not None else 0.0

    def _on_hil_state_quaternion(self, msg, src) -> None:
        if src[1] != SIM_COMPONENT:
            return
        t = msg.time_usec * 1e-6
        self._tick(t)
        q = tuple(float(v) for v in msg.attitude_quaternion)
        self.truth.append((t, msg.lat * 1e-7, msg.lon * 1e-7, msg.alt * 1e-3, euler_from_quat(q)))

    def _on_position_target_local_ned(self, msg, src) -> None:
        t = msg.time_boot_ms * 1e-3
        self._tick(t)
        row = (msg.x, msg.y, msg.z, msg.yaw)
        if all(math.isfinite(v) for v in row):
            self.ref_t.append(t)
            self.ref.append(row)

    def _on_local_position_ned(self, msg, src) -> None:
        t = msg.time_boot_ms * 1e-3
        self._tick(t)
        if src[1] == AUTOPILOT_COMPONENT:
            self.est_t.append(t)
            self.est.append((msg.x, msg.y, msg.z))

    def _on_attitude(self, msg, src) -> None:
        self._tick(msg.time_boot_ms * 1e-3)

    def _on_servo_output_raw(self, msg, src) -> None:
        # time_usec is uint32 here: only as the sample's stamp, never for the clock.
        raw = [getattr(msg, f"servo{i}_raw") for i in range(1, 7)]
        self.rotor_t.append(msg.time_usec * 1e-6)
        self.rotor.append([min(max((r - 1000) / 1000.0, 0.0), 1.0) for r in raw])

    def _on_named_value_float(self, msg, src) -> None:
        name = decode_param_id(msg.name)
        if name in ("U1", "U2", "U3", "U4"):
            t = msg.time_boot_ms * 1e-3
            self._tick(t)
            self.u_rows.setdefault(t, [math.nan] * 4)[int(name[1]) - 1] = msg.value
        elif (m := _EFF_NAME.match(name)) is not None:
            t = msg.time_boot_ms * 1e-3
            self._tick(t)
            self.eff_rows.setdefault(t, [math.nan] * 6)[int(m.group(1)) - 1] = msg.value

    def _on_home_position(self, msg, src) -> None:
        self.homes.append(GeoOrigin(msg.latitude * 1e-7, msg.longitude * 1e-7, msg.altitude * 1e-3))
        self.home_local.append((msg.x, msg.y, msg.z))

    def _on_heartbeat(self, msg, src) -> None:
        if src[1] != AUTOPILOT_COMPONENT:
            return
        t = self._now()
        armed = modes.is_armed(msg.base_mode)
        self.log.modes.append((t, modes.name(msg.base_mode, msg.custom_mode), armed))
        if (self.log.mission_start_s is None and armed
                and modes.is_mission(msg.base_mode, msg.custom_mode)):
            self.log.mission_start_s = self._starter_ack_s if self._starter_ack_s is not None else t
        self._starter_ack_s = None

    def _on_command_ack(self, msg, src) -> None:
        t = self._now()
        if src[1] == AUTOPILOT_COMPONENT and msg.command in _STARTERS \
                and msg.result == mavlink.MAV_RESULT_ACCEPTED:
            self._starter_ack_s = t
        if msg.command == mavlink.MAV_CMD_INJECT_FAILURE:
            result = mavlink.enums["MAV_RESULT"][msg.result].name if msg.result in mavlink.enums[
                "MAV_RESULT"] else str(msg.result)
            self.log.events.append((t, f"INJECT_FAILURE {result.removeprefix('MAV_RESULT_')}"))

    def _on_param_value(self, msg, src) -> None:
        match = _LOSS_PARAM.match(decode_param_id(msg.param_id))
        if src[1] == SIM_COMPONENT and match:
            self.log.losses.append((self._now(), int(match.group(1)), float(msg.param_value)))

    def _on_statustext(self, msg, src) -> None:
        text = self._assembler.feed(msg)
        if text is not None:
            self.log.events.append((self._now(), text))

    def _on_mission_item_reached(self, msg, src) -> None:
        self.log.items_reached.append((self._now(), msg.seq))

    def finish(self) -> FlightLog:
        log = self.log
        if log.lost_frames:
            log.notes.append(f"{log.lost_frames} of the vehicle's frames are missing from the recording")
        if self.homes:
            log.home = self.homes[0]
            moved = max(math.dist((0.0, 0.0, 0.0), log.home.to_ned(h.lat_deg, h.lon_deg, h.alt_m))
                        for h in self.homes)
            if moved > 0.01:
                log.notes.append(f"HOME_POSITION moved by {moved:.3f} m during the log; the first one is used")
        if self.truth:
            # The truth is placed around where the vehicle truly started (the paper's
            # (0, 0, 0)); the reference is in the vehicle's own frame, whose origin is
            # where it BELIEVES it started. Their offset is real navigation error and
            # stays in the tracking error. Converting with HOME_POSITION instead would
            # add the GPS-averaged origin altitude's error, which the vehicle never
            # flies (its vertical estimate is referenced to the baro at the start).
            origin = GeoOrigin(*self.truth[0][1:4])
            if log.home is not None:
                offset = origin.to_ned(log.home.lat_deg, log.home.lon_deg, log.home.alt_m)
                log.notes.append("vehicle home (HOME_POSITION) is %.3f m N, %.3f m E, %.3f m D of the true "
                                 "start" % offset)
                # in the vehicle's frame: where the home point lies in it, plus the start about home
                log.start_in_home_m = tuple(a + b for a, b in zip(
                    self.home_local[0], log.home.to_ned(*self.truth[0][1:4])))
            rows = [(*origin.to_ned(lat, lon, alt), *eul) for _, lat, lon, alt, eul in self.truth]
            t, v = _sorted([r[0] for r in self.truth], rows, 6)
            log.truth_t_s, log.truth_p_W_m, log.truth_euler_rad = t, v[:, :3], v[:, 3:]
        t, v = _sorted(self.ref_t, self.ref, 4)
        log.ref_t_s, log.ref_p_W_m, log.ref_yaw_rad = t, v[:, :3], v[:, 3]
        log.est_t_s, log.est_p_W_m = _sorted(self.est_t, self.est, 3)
        log.rotor_t_s, log.rotor_norm = _sorted(self.rotor_t, self.rotor, 6)
        log.u_t_s, log.u = _sorted(list(self.u_rows), list(self.u_rows.values()), 4)
        log.eff_t_s, log.eff = _sorted(list(self.eff_rows), list(self.eff_rows.values()), 6)
        return log


# What mq-scenario's report reads when it draws no figures (its window starts at the
# vehicle's own "mission started at t" text): a tlog reader need not build the other
# messages (ground/tlog.py, ``decode``). The FlightLog of such a read has no rotor series
# (NAMED_VALUE_FLOAT is read: the report's fdi block needs MOTn_EFF), and its untimed
# events (texts, modes, ACKs, items reached) are
# stamped on the truth, reference and estimate clock alone, up to one 50 Hz telemetry
# period earlier than in a full read (so mission_start_s may be too). Its truth,
# reference, estimate, lost frames and notes are the full read's.
REPORT_MESSAGES = frozenset({
    mavlink.MAVLINK_MSG_ID_HIL_STATE_QUATERNION, mavlink.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED,
    mavlink.MAVLINK_MSG_ID_HEARTBEAT, mavlink.MAVLINK_MSG_ID_COMMAND_ACK, mavlink.MAVLINK_MSG_ID_PARAM_VALUE,
    mavlink.MAVLINK_MSG_ID_STATUSTEXT, mavlink.MAVLINK_MSG_ID_MISSION_ITEM_REACHED,
    mavlink.MAVLINK_MSG_ID_HOME_POSITION, mavlink.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT,
    mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
})


def extract(messages) -> FlightLog:
    """Build the FlightLog of a message sequence in record order (FrameHeaders count for
    the recording's sequence gaps only)."""
    ex = _Extractor()
    for msg in messages:
        ex.feed(msg)
    return ex.finish()
