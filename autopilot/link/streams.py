"""When telemetry goes out: message intervals in SIM time, and the commands that change them.

Owns: StreamScheduler (default interval per message, MAV_CMD_SET_MESSAGE_INTERVAL
semantics -1 disable / 0 default / > 0 microseconds, one-shot requests) and
TelemetryService, which runs the scheduler every control step, builds the due
messages from the latest VehicleSnapshot, sends MISSION_CURRENT and CURRENT_MODE
also on change (mission.md "Monitor Mission Progress", standard_modes.md), and
provides the command handlers for SET_MESSAGE_INTERVAL, REQUEST_MESSAGE and
REQUEST_AUTOPILOT_CAPABILITIES. Intervals are sim time: at speedup X the
ground sees X times the rate in wall time, and a tlog gets the same number of
samples per simulated second at any speed. The effective rate is capped by how
often ``tick`` runs (once per control step, 250 Hz by default).
While the sim is stopped sim time does not advance; the wiring must then tick
with a time it advances itself so HEARTBEAT keeps flowing.

Must not: open sockets, read clocks or print.
"""
from __future__ import annotations

import heapq
import math

from autopilot.link import modes, telemetry
from autopilot.link.snapshot import VehicleSnapshot
from mqshared.mavlink_ids import mavlink

_S = 1_000_000
_FAST = 20_000          # 50 Hz sim time: enough samples in a tlog for IAE per axis
DEFAULT_INTERVALS_US: dict[int, int] = {
    mavlink.MAVLINK_MSG_ID_HEARTBEAT: _S,
    mavlink.MAVLINK_MSG_ID_SYS_STATUS: _S,
    mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: _S,
    mavlink.MAVLINK_MSG_ID_BATTERY_STATUS: _S,
    mavlink.MAVLINK_MSG_ID_HOME_POSITION: _S,
    mavlink.MAVLINK_MSG_ID_MISSION_CURRENT: _S,
    mavlink.MAVLINK_MSG_ID_CURRENT_MODE: 2 * _S,       # "nominally 0.5 Hz" (CURRENT_MODE)
    mavlink.MAVLINK_MSG_ID_GPS_RAW_INT: 200_000,      # half the sim's 10 Hz GPS
    mavlink.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED: _FAST,   # first: phase 0, with the truth
    mavlink.MAVLINK_MSG_ID_ATTITUDE: _FAST,
    mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED: _FAST,
    mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: _FAST,
    mavlink.MAVLINK_MSG_ID_ATTITUDE_TARGET: _FAST,
    mavlink.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW: _FAST,
    mavlink.MAVLINK_MSG_ID_ESTIMATOR_STATUS: 500_000,  # sent only by an estimator with a health record
}
DISABLED, DEFAULT = -1, 0
STAGGER_US = 4_000      # one control period at 250 Hz


def _is_index(value: float) -> bool:
    return math.isfinite(value) and value >= 0 and value == int(value)


class StreamScheduler:
    """Per-message intervals in sim microseconds; ``due`` says what to send now."""

    def __init__(self, defaults: dict[int, int] | None = None, streamable: set[int] | None = None):
        self._defaults = dict(DEFAULT_INTERVALS_US if defaults is None else defaults)
        self._streamable = set(self._defaults) | set(streamable or ())
        self._interval = dict(self._defaults)         # insertion order = order of sending
        for msg_id in sorted(self._streamable - set(self._defaults)):
            self._interval[msg_id] = DISABLED
        self._next: dict[int, int | None] = {m: None for m in self._interval}
        # k-th stream of each rate, in declaration order: POSITION_TARGET_LOCAL_NED is the
        # first 50 Hz one, so it keeps phase 0 (see due()).
        self._stagger = {}
        for m, interval in self._interval.items():
            self._stagger[m] = STAGGER_US * sum(1 for other in self._stagger if self._interval[other] == interval)
        self._oneshots: list[int] = []
        self._last_t: int | None = None
        # The enabled streams' next times as a heap of (time, rank = order of sending, id),
        # so that a step looks only at what is due; an entry whose time is no longer the
        # stream's (_next) is stale and dropped when it surfaces. _fresh: the streams whose
        # rhythm starts at the next call.
        self._rank = {m: i for i, m in enumerate(self._interval)}
        self._heap: list[tuple[int, int, int]] = []
        self._fresh = set(self._interval)
        # Earliest sim time anything is due: lets the caller skip building a
        # snapshot on the control steps where nothing would be sent.
        self.next_due_us = 0

    def interval_us(self, msg_id: int) -> int:
        """MESSAGE_INTERVAL semantics: -1 disabled, 0 not available, > 0 the interval."""
        if msg_id not in self._interval:
            return 0
        return self._interval[msg_id]

    def set_interval(self, msg_id: int, interval_us: float) -> int:
        """MAV_CMD_SET_MESSAGE_INTERVAL: -1 disable, 0 default, > 0 us. Returns
        MAV_RESULT: UNSUPPORTED for a message we cannot stream, DENIED for a bad interval."""
        if msg_id not in self._streamable:
            return mavlink.MAV_RESULT_UNSUPPORTED
        if not (interval_us == DISABLED or interval_us >= 0):
            return mavlink.MAV_RESULT_DENIED
        if interval_us == DEFAULT:
            interval_us = self._defaults.get(msg_id, DISABLED)
        self._interval[msg_id] = int(interval_us)
        self._next[msg_id] = None                    # start the new rhythm at the next call
        self._fresh.add(msg_id)
        self.next_due_us = 0
        return mavlink.MAV_RESULT_ACCEPTED

    def request(self, msg_id: int) -> None:
        """One-shot (MAV_CMD_REQUEST_MESSAGE): ``msg_id`` is due at the next call."""
        if msg_id not in self._oneshots:
            self._oneshots.append(msg_id)
        self.next_due_us = 0

    def due(self, time_usec: int) -> list[int]:
        """Message ids to send at sim time ``time_usec``: periodic ones whose time
        has come, in the order of sending, then pending one-shots. Time going
        backwards (a sim restart) restarts every stream."""
        if self._last_t is not None and time_usec < self._last_t:
            self._next = {m: None for m in self._next}
            self._heap, self._fresh = [], set(self._interval)
        self._last_t = time_usec
        heap, nexts = self._heap, self._next
        if self._fresh:
            self._start(time_usec)
        due = []
        while heap and heap[0][0] <= time_usec:
            nxt, rank, msg_id = heapq.heappop(heap)
            if nexts[msg_id] != nxt:
                continue                    # stale: the stream was restarted or disabled
            due.append((rank, msg_id))
            # keep the grid (no drift), but never schedule into the past after a jump
            interval = self._interval[msg_id]
            nxt += interval
            if nxt <= time_usec:
                nxt = time_usec + interval
            nexts[msg_id] = nxt
            heapq.heappush(heap, (nxt, rank, msg_id))
        out = [msg_id for _, msg_id in sorted(due)] if len(due) > 1 else [m for _, m in due]
        if self._oneshots:
            out += [m for m in self._oneshots if m not in out]
            self._oneshots.clear()
        while heap and nexts[heap[0][2]] != heap[0][0]:
            heapq.heappop(heap)             # a stale entry must not say when the next one is due
        self.next_due_us = heap[0][0] if heap else time_usec + 1_000_000
        return out

    def _start(self, time_usec: int) -> None:
        """New rhythms for the fresh streams (disabled ones just lose their time).

        Staggered: the k-th stream of a rate k control periods in, so the streams of one
        rate do not all fall on the same step (each burst of packing would delay the
        vehicle's answer to the next HIL_SENSOR in lockstep). On an absolute grid
        (multiples of the interval, plus the stagger), so a stream with stagger 0
        (POSITION_TARGET_LOCAL_NED) is sampled at the same sim times as the forwarded
        ground truth, whenever the vehicle started streaming."""
        for msg_id in self._fresh:
            interval = self._interval[msg_id]
            if interval <= 0:
                self._next[msg_id] = None
                continue
            phase = self._stagger[msg_id] % interval
            nxt = self._next[msg_id] = phase + interval * -(-(time_usec - phase) // interval)
            heapq.heappush(self._heap, (nxt, self._rank[msg_id], msg_id))
        self._fresh.clear()


class TelemetryService:
    """Streams telemetry from snapshots and answers the stream-control commands."""

    def __init__(self, scheduler: StreamScheduler | None = None, sw_version: tuple[int, int, int] = (0, 1, 0),
                 custom_version: bytes = b""):
        self.scheduler = scheduler or StreamScheduler(streamable=set(telemetry.BUILDERS))
        self.sw_version, self.custom_version = sw_version, custom_version
        self.last: VehicleSnapshot | None = None
        self._mission_key = None
        self._mode = None

    def tick(self, snapshot: VehicleSnapshot) -> list:
        """Messages to send now, for the snapshot at sim time snapshot.time_usec."""
        self.last = snapshot
        ids = self.scheduler.due(snapshot.time_usec)
        mission_key = (snapshot.mission_seq, snapshot.mission_total, snapshot.mission_state)
        if self._mission_key is not None and mission_key != self._mission_key:
            ids.append(mavlink.MAVLINK_MSG_ID_MISSION_CURRENT)
        if self._mode is not None and snapshot.mode != self._mode:
            ids.append(mavlink.MAVLINK_MSG_ID_CURRENT_MODE)
        self._mission_key, self._mode = mission_key, snapshot.mode
        out, seen = [], set()
        for msg_id in ids:
            if msg_id in seen or msg_id not in telemetry.BUILDERS:
                continue
            seen.add(msg_id)
            msg = telemetry.build(msg_id, snapshot)
            if msg is not None:
                out.append(msg)
        return out

    def autopilot_version(self):
        return telemetry.autopilot_version(self.sw_version, self.custom_version)

    def handle_set_message_interval(self, req) -> tuple:
        """Handler for MAV_CMD_SET_MESSAGE_INTERVAL (param1 id, param2 interval us)."""
        msg_id = int(req.param(1))
        result = self.scheduler.set_interval(msg_id, req.param(2))
        if result == mavlink.MAV_RESULT_UNSUPPORTED:
            return result, f"SET_MESSAGE_INTERVAL: message {msg_id} is not streamed"
        if result != mavlink.MAV_RESULT_ACCEPTED:
            return result, f"SET_MESSAGE_INTERVAL: bad interval {req.param(2):g} us"
        return result, None

    def handle_request_message(self, req) -> tuple:
        """Handler for MAV_CMD_REQUEST_MESSAGE (param1 id, param2 index/id where the
        message defines one). Static answers go right after the ACK; snapshot
        messages go out with the next tick."""
        msg_id, p2 = int(req.param(1)), req.param(2)
        if msg_id == mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            return mavlink.MAV_RESULT_ACCEPTED, None, [self.autopilot_version()]
        if msg_id == mavlink.MAVLINK_MSG_ID_AVAILABLE_MODES:
            msgs = modes.available_modes_messages(int(p2) if _is_index(p2) else -1)
            if not msgs:
                return mavlink.MAV_RESULT_DENIED, f"AVAILABLE_MODES: no mode index {p2:g}"
            return mavlink.MAV_RESULT_ACCEPTED, None, msgs
        if msg_id == mavlink.MAVLINK_MSG_ID_MESSAGE_INTERVAL:
            if not _is_index(p2):
                return mavlink.MAV_RESULT_DENIED, "MESSAGE_INTERVAL: param2 must be a message id"
            target = int(p2)
            return mavlink.MAV_RESULT_ACCEPTED, None, [
                mavlink.MAVLink_message_interval_message(target, self.scheduler.interval_us(target))]
        if msg_id not in telemetry.BUILDERS:
            return mavlink.MAV_RESULT_UNSUPPORTED, f"REQUEST_MESSAGE: message {msg_id} is not available"
        if self.last is not None and telemetry.build(msg_id, self.last) is None:
            return (mavlink.MAV_RESULT_TEMPORARILY_REJECTED,
                    f"REQUEST_MESSAGE: message {msg_id} not available yet")
        self.scheduler.request(msg_id)
        return mavlink.MAV_RESULT_ACCEPTED, None

    def handle_request_capabilities(self, req) -> tuple:
        """Handler for MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES (param1 1 = send)."""
        if req.param(1) == 1.0:
            return mavlink.MAV_RESULT_ACCEPTED, None, [self.autopilot_version()]
        return mavlink.MAV_RESULT_ACCEPTED, None
