"""PX4's custom_mode layout, which our vehicle reports and the ground decodes.

Owns: the PX4 mode numbers (px4_custom_mode.h: PX4_CUSTOM_MAIN_MODE_*,
PX4_CUSTOM_SUB_MODE_AUTO_*) and the HEARTBEAT.custom_mode layout, main mode in
bits 16-23 and sub mode in bits 24-31. MAVSDK decodes every non-ArduPilot
vehicle this way, so the vehicle encodes its modes so (docs/architecture.md).
pymavlink's dialect carries no PX4 mode numbers, so they are named here once.

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

MAIN_MANUAL, MAIN_ALTCTL, MAIN_POSCTL, MAIN_AUTO = 1, 2, 3, 4
MAIN_ACRO, MAIN_OFFBOARD, MAIN_STABILIZED = 5, 6, 7
SUB_READY, SUB_TAKEOFF, SUB_LOITER, SUB_MISSION, SUB_RTL, SUB_LAND = 1, 2, 3, 4, 5, 6
# Ours, not PX4's: the relaxed (spinning) hover of issue 11, an AUTO sub-mode above PX4's last
# (AUTO_VTOL_TAKEOFF = 10), so that no PX4 mode is misread for it.
SUB_SPIN = 16

_MAIN_SHIFT, _SUB_SHIFT, _BYTE = 16, 24, 0xFF


def encode(main: int, sub: int = 0) -> int:
    """HEARTBEAT.custom_mode of PX4 mode (main, sub)."""
    return (main << _MAIN_SHIFT) | (sub << _SUB_SHIFT)


def split(custom_mode: int) -> tuple[int, int]:
    """(main, sub) of a PX4-layout custom_mode."""
    return (custom_mode >> _MAIN_SHIFT) & _BYTE, (custom_mode >> _SUB_SHIFT) & _BYTE
