"""MAVLink for the rotor-effectiveness estimate: NAMED_VALUE_FLOAT MOT1_EFF..MOT6_EFF.

Owns: the names and the encoding (MAVLink has no standard effectiveness message;
QGroundControl's MAVLink Inspector plots NAMED_VALUE_FLOAT). Values are k_i = 1 - beta_i
as the autopilot estimates it, in [0, 1]. The decisions go out as STATUSTEXT
(autopilot/fault_manager.py's texts) and the SYS_STATUS motor-outputs health bit
(autopilot/link/telemetry.py).
"""
from __future__ import annotations

from autopilot.link.step_telemetry import named_floats
from mqshared.hil_codec import Framer
from mqshared.names import motor_eff_name

EFF_NAMES = tuple(motor_eff_name(i).encode() for i in range(1, 7))


def effectiveness_frames(framer: Framer, time_boot_ms: int, k) -> list[bytes]:
    """One NAMED_VALUE_FLOAT frame per rotor, k clipped to [0, 1]."""
    return named_floats(framer, time_boot_ms, EFF_NAMES, [min(max(float(v), 0.0), 1.0) for v in k])
