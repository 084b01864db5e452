"""The vehicle's flight modes as MAVLink encodes them, derived from the mode table.

Owns: for each row of mqshared/flight_modes.py (one FlightMode each),
- HEARTBEAT.custom_mode in PX4's layout (px4_custom_mode.h: main mode in bits
  16-23, sub mode in bits 24-31). MAVSDK commands every non-ArduPilot autopilot
  so, e.g. it starts a mission with MAV_CMD_DO_SET_MODE(p1 = CUSTOM_MODE_ENABLED
  [+ SAFETY_ARMED], p2 = 4, p3 = 4);
- the standard-modes microservice (mavlink-devguide services/standard_modes.md):
  MAV_STANDARD_MODE per mode, AVAILABLE_MODES, CURRENT_MODE, decoding
  MAV_CMD_DO_SET_STANDARD_MODE;
- HEARTBEAT.base_mode flags.
Decoding refuses unknown modes with the MAV_RESULT the spec asks for and a
reason; it never changes anything itself (the commander does, and refuses the
modes a GCS may not select).

Must not: open sockets, read clocks or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from autopilot.topics import FlightMode
from mqshared.flight_modes import MODES as _TABLE, ModeSpec
from mqshared.mavlink_ids import mavlink

from mqshared import px4_modes as px4


@dataclass(frozen=True)
class ModeEncoding:
    """One flight mode as MAVLink knows it."""

    mode: FlightMode
    spec: ModeSpec
    standard_mode: int      # MAV_STANDARD_MODE (NON_STANDARD when the table names none)

    @property
    def custom_mode(self) -> int:
        return self.spec.custom_mode

    @property
    def name(self) -> str:
        """AVAILABLE_MODES.mode_name, shown by ground tools."""
        return self.spec.name

    @property
    def properties(self) -> int:
        """AVAILABLE_MODES.properties (MAV_MODE_PROPERTY flags)."""
        return 0 if self.spec.gcs_selectable else mavlink.MAV_MODE_PROPERTY_NOT_USER_SELECTABLE


def _encoding(spec: ModeSpec) -> ModeEncoding:
    standard = (mavlink.MAV_STANDARD_MODE_NON_STANDARD if spec.standard is None
                else getattr(mavlink, "MAV_STANDARD_MODE_" + spec.standard))
    return ModeEncoding(FlightMode[spec.name], spec, standard)


# Order is the AVAILABLE_MODES index (1-based), the table's order.
MODES: tuple[ModeEncoding, ...] = tuple(_encoding(spec) for spec in _TABLE)
_BY_MODE = {e.mode: e for e in MODES}
_BY_PX4 = {(e.spec.px4_main, e.spec.px4_sub): e for e in MODES}
_BY_STANDARD = {e.standard_mode: e for e in MODES if e.spec.standard is not None}


@dataclass(frozen=True)
class ModeDecision:
    """Result of decoding a mode command: a mode, or a MAV_RESULT and a reason."""

    mode: FlightMode | None
    result: int
    reason: str | None = None


def custom_mode(mode: FlightMode) -> int:
    """HEARTBEAT.custom_mode for ``mode`` (PX4 layout)."""
    return _BY_MODE[mode].custom_mode


def mode_from_custom_mode(value: int) -> FlightMode | None:
    """Inverse of custom_mode(); None for a value no mode of ours has."""
    e = _BY_PX4.get(px4.split(value))
    return e.mode if e is not None and e.custom_mode == value else None


def base_mode(armed: bool) -> int:
    """HEARTBEAT.base_mode: custom mode in use; every mode of ours is automatic
    and attitude-stabilised (as PX4 reports its AUTO modes); armed flag."""
    flags = (mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
             | mavlink.MAV_MODE_FLAG_GUIDED_ENABLED | mavlink.MAV_MODE_FLAG_AUTO_ENABLED)
    return flags | (mavlink.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0)


def _as_byte(value: float) -> int | None:
    if not math.isfinite(value) or value != int(value) or not 0 <= value <= 0xFF:
        return None
    return int(value)


def decode_set_mode(p1: float, p2: float, p3: float) -> ModeDecision:
    """MAV_CMD_DO_SET_MODE: p1 base-mode flags, p2 PX4 main mode, p3 PX4 sub mode.

    The SAFETY_ARMED bit of p1 is ignored: MAVSDK sets it when it believes the
    vehicle armed; arming is MAV_CMD_COMPONENT_ARM_DISARM's job.
    """
    base, main, sub = _as_byte(p1), _as_byte(p2), _as_byte(0.0 if math.isnan(p3) else p3)
    if base is None or main is None or sub is None:
        return ModeDecision(None, mavlink.MAV_RESULT_DENIED,
                            f"DO_SET_MODE {p1:g}/{p2:g}/{p3:g}: not mode bytes")
    if not base & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
        return ModeDecision(None, mavlink.MAV_RESULT_DENIED,
                            "DO_SET_MODE: only custom modes (PX4 layout) are supported")
    e = _BY_PX4.get((main, sub))
    if e is None:
        return ModeDecision(None, mavlink.MAV_RESULT_DENIED,
                            f"DO_SET_MODE: no mode with main {main} sub {sub}")
    return ModeDecision(e.mode, mavlink.MAV_RESULT_ACCEPTED)


def decode_standard_mode(p1: float) -> ModeDecision:
    """MAV_CMD_DO_SET_STANDARD_MODE: p1 MAV_STANDARD_MODE; unsupported -> FAILED
    (the command's definition in common.xml asks for MAV_RESULT_FAILED)."""
    value = _as_byte(p1)
    e = _BY_STANDARD.get(value) if value is not None else None
    if e is None:
        return ModeDecision(None, mavlink.MAV_RESULT_FAILED,
                            f"standard mode {p1:g} is not supported")
    return ModeDecision(e.mode, mavlink.MAV_RESULT_ACCEPTED)


def mode_from_command(command: int, params: Sequence[float]) -> ModeDecision:
    """Decode DO_SET_MODE or DO_SET_STANDARD_MODE given params 1..7 (index 0 = param1)."""
    if command == mavlink.MAV_CMD_DO_SET_MODE:
        return decode_set_mode(params[0], params[1], params[2])
    if command == mavlink.MAV_CMD_DO_SET_STANDARD_MODE:
        return decode_standard_mode(params[0])
    return ModeDecision(None, mavlink.MAV_RESULT_UNSUPPORTED, f"command {command} sets no mode")


def available_modes_messages(index: int) -> list:
    """AVAILABLE_MODES for REQUEST_MESSAGE param2: 0 = every mode, 1..n = that one,
    anything else = [] (the caller refuses the request)."""
    n = len(MODES)
    if index == 0:
        chosen = list(enumerate(MODES, start=1))
    elif 1 <= index <= n:
        chosen = [(index, MODES[index - 1])]
    else:
        return []
    return [mavlink.MAVLink_available_modes_message(n, i, e.standard_mode, e.custom_mode, e.properties,
                                                    e.name.encode("ascii"))
            for i, e in chosen]


def current_mode_message(mode: FlightMode, intended: FlightMode | None = None):
    """CURRENT_MODE; ``intended`` is the last commanded mode (None = unknown -> 0)."""
    e = _BY_MODE[mode]
    intended_custom = _BY_MODE[intended].custom_mode if intended is not None else 0
    return mavlink.MAVLink_current_mode_message(e.standard_mode, e.custom_mode, intended_custom)
