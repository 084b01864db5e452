"""The commander's arming and mode-entry checks (pure): why a command is refused, or None.

Owns: the preconditions of arming, disarming and selecting a mode, read from the
mode table (mqshared/flight_modes.py: armable, needs_mission, airborne_only,
gcs_selectable). Each check returns the reason a person reads, or None to go on;
checking changes nothing.

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from autopilot.topics import FlightMode
from mqshared.flight_modes import MODES

SPEC = {FlightMode[m.name]: m for m in MODES}       # each mode's row of the shared table
_ARMABLE = [m.name for m in MODES if m.armable and m.gcs_selectable]
_ARMABLE_TEXT = ", ".join(_ARMABLE[:-1]) + " or " + _ARMABLE[-1] if len(_ARMABLE) > 1 else "".join(_ARMABLE)


def mission_refusal(mode: FlightMode, flyable: bool) -> str | None:
    return "no mission loaded" if SPEC[mode].needs_mission and not flyable else None


def arm_refusal(mode: FlightMode, *, hil: bool, estimate_valid: bool, flyable: bool, in_air: bool,
                force: bool) -> str | None:
    """Why arming in ``mode`` is refused now."""
    if not hil:
        return "no sensor data: HIL link down"
    if not estimate_valid:
        return "estimator not ready"
    refusal = mission_refusal(mode, flyable)
    if refusal is not None:
        return refusal
    if not SPEC[mode].armable:
        return f"cannot arm in {mode.name}: select {_ARMABLE_TEXT}"
    if in_air and not force:
        return "not on the ground: arming in the air needs force"
    return None


def disarm_refusal(*, in_air: bool, force: bool) -> str | None:
    return "in the air: disarm refused unless forced" if in_air and not force else None


def mode_refusal(mode: FlightMode, *, flyable: bool, armed: bool, in_air: bool) -> str | None:
    """Why a command selecting ``mode`` (not the current one) is refused now."""
    if not SPEC[mode].gcs_selectable:
        return f"mode {mode.name} is not selectable by command"
    refusal = mission_refusal(mode, flyable)
    if refusal is not None:
        return refusal
    if armed and SPEC[mode].airborne_only and not in_air:
        return f"on the ground: {mode.name} refused"
    return None
