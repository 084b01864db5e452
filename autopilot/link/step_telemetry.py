"""MAVLink for one control step's record (autopilot/pipeline.py StepRecord): the encodings.

Owns: the commander's Severity and MissionState as MAVLink numbers (named constants,
one table each), and the step's NAMED_VALUE streams, which MAVLink has no standard
message for (QGroundControl's MAVLink Inspector plots them):
- ``U1``..``U4``: the controller's virtual controls (N, N m; the paper's Fig. 9);
- ``U1_UNAL``..``U4_UNAL``: what the allocator could not give of them (N, N m);
- ``MOT_SAT`` (NAMED_VALUE_INT): bit i-1 set while rotor i is at 0 or at W_max.
These go out as frames packed from their fields (mqshared/hil_codec.py Framer.pack_fields,
the same bytes as the messages'): a pymavlink object each would cost ~2 us more.
Must not: open sockets, read clocks or print.
"""
from __future__ import annotations

from autopilot.allocation import Allocation
from autopilot.commander_types import MissionState, Severity
from autopilot.topics import Wrench
from mqshared.hil_codec import Framer, Kind
from mqshared.mavlink_ids import mavlink

SEVERITY = {
    Severity.EMERGENCY: mavlink.MAV_SEVERITY_EMERGENCY, Severity.ALERT: mavlink.MAV_SEVERITY_ALERT,
    Severity.CRITICAL: mavlink.MAV_SEVERITY_CRITICAL, Severity.ERROR: mavlink.MAV_SEVERITY_ERROR,
    Severity.WARNING: mavlink.MAV_SEVERITY_WARNING, Severity.NOTICE: mavlink.MAV_SEVERITY_NOTICE,
    Severity.INFO: mavlink.MAV_SEVERITY_INFO, Severity.DEBUG: mavlink.MAV_SEVERITY_DEBUG,
}
MISSION_STATE = {
    MissionState.NO_MISSION: mavlink.MISSION_STATE_NO_MISSION,
    MissionState.NOT_STARTED: mavlink.MISSION_STATE_NOT_STARTED,
    MissionState.ACTIVE: mavlink.MISSION_STATE_ACTIVE, MissionState.PAUSED: mavlink.MISSION_STATE_PAUSED,
    MissionState.COMPLETE: mavlink.MISSION_STATE_COMPLETE,
}
U_NAMES = (b"U1", b"U2", b"U3", b"U4")
UNALLOCATED_NAMES = (b"U1_UNAL", b"U2_UNAL", b"U3_UNAL", b"U4_UNAL")
SATURATION_NAME = b"MOT_SAT"
# Wire order of both: time_boot_ms, value, name.
NAMED_VALUE_FLOAT = Kind(mavlink.MAVLink_named_value_float_message)
NAMED_VALUE_INT = Kind(mavlink.MAVLink_named_value_int_message)


def named_floats(framer: Framer, time_boot_ms: int, names, values) -> list[bytes]:
    """One NAMED_VALUE_FLOAT frame per (name, value)."""
    ms = time_boot_ms & 0xFFFFFFFF
    return [framer.pack_fields(NAMED_VALUE_FLOAT, ms, value, name) for name, value in zip(names, values)]


def _wrench(w: Wrench) -> tuple[float, float, float, float]:
    return w.thrust_n, w.roll_nm, w.pitch_nm, w.yaw_nm


def control_frames(framer: Framer, time_boot_ms: int, wrench: Wrench) -> list[bytes]:
    """NAMED_VALUE_FLOAT U1..U4."""
    return named_floats(framer, time_boot_ms, U_NAMES, _wrench(wrench))


def allocation_frames(framer: Framer, time_boot_ms: int, allocation: Allocation) -> list[bytes]:
    """NAMED_VALUE_FLOAT U1_UNAL..U4_UNAL and NAMED_VALUE_INT MOT_SAT."""
    mask = sum(1 << i for i, sat in enumerate(allocation.saturated) if sat)
    return named_floats(framer, time_boot_ms, UNALLOCATED_NAMES, _wrench(allocation.unallocated)) + [
        framer.pack_fields(NAMED_VALUE_INT, time_boot_ms & 0xFFFFFFFF, mask, SATURATION_NAME)]
