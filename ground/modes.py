"""The vehicle's flight modes as they appear in HEARTBEAT.custom_mode (PX4 layout).

Owns: naming modes for people and which of them a user may set, both derived
from the shared mode table (mqshared/flight_modes.py), on top of the PX4 layout
in mqshared/px4_modes.py (main mode in bits 16-23, sub mode in bits 24-31).
PX4 modes that are not ours get PX4's names.

Must not: do I/O.
"""
from __future__ import annotations

from mqshared.flight_modes import MODES as _TABLE, Plan, selectable_names
from mqshared.mavlink_ids import mavlink
from mqshared.px4_modes import (MAIN_ACRO, MAIN_ALTCTL, MAIN_AUTO, MAIN_MANUAL, MAIN_OFFBOARD,
                                MAIN_POSCTL, MAIN_STABILIZED, SUB_LOITER, SUB_MISSION, SUB_READY,
                                encode, split)

__all__ = ["MAIN_AUTO", "SUB_LOITER", "SUB_MISSION", "SETTABLE", "encode", "split", "name", "is_mission",
           "is_armed"]

_MAIN_NAMES = {
    MAIN_MANUAL: "MANUAL", MAIN_ALTCTL: "ALTCTL", MAIN_POSCTL: "POSCTL", MAIN_AUTO: "AUTO",
    MAIN_ACRO: "ACRO", MAIN_OFFBOARD: "OFFBOARD", MAIN_STABILIZED: "STABILIZED",
}
# Our vehicle's modes by (main, sub), then PX4's AUTO.READY, which is not one of ours.
_NAMES = {(m.px4_main, m.px4_sub): m.name for m in _TABLE}
_NAMES.setdefault((MAIN_AUTO, SUB_READY), "READY")
_BY_NAME = {m.name: m for m in _TABLE}
# The modes a user may ask for by name: (main, sub), in table order.
SETTABLE = {n: (_BY_NAME[n].px4_main, _BY_NAME[n].px4_sub) for n in selectable_names(_TABLE)}
_MISSION = {(m.px4_main, m.px4_sub) for m in _TABLE if m.plan is Plan.MISSION}


def name(base_mode: int, custom_mode: int) -> str:
    """A short mode name; ``custom:0x...`` when the vehicle reports no custom mode."""
    if not base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
        return f"custom:0x{custom_mode:08x}"
    main, sub = split(custom_mode)
    if (main, sub) in _NAMES:
        return _NAMES[main, sub]
    return _MAIN_NAMES.get(main, f"custom:0x{custom_mode:08x}")


def is_mission(base_mode: int, custom_mode: int) -> bool:
    return bool(base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED) and split(custom_mode) in _MISSION


def is_armed(base_mode: int) -> bool:
    return bool(base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
