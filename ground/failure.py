"""Actuator faults in the sim, from the ground: total loss, partial loss, timed faults, clear.

Owns the ground side of DESIGN 3's fault interface:
- total loss / clear now: MAV_CMD_INJECT_FAILURE to the sim component (param1
  FAILURE_UNIT_SYSTEM_MOTOR, param2 FAILURE_TYPE_OFF or FAILURE_TYPE_OK, param3
  motor 1..6, 0 = all), the standard command PX4 and MAVSDK use;
- partial loss now: PARAM_SET SIM_MOTn_LOSS = beta (0 healthy .. 1 lost);
- a fault at an exact SIM time (so lockstep speed never shifts it): PARAM_SET
  SIM_MOTn_TLOSS = beta, then SIM_MOTn_AT_S = t (the sim applies it at t; -1 = none);
- the faults in force: the sim's SIM_MOT1_LOSS..SIM_MOT6_LOSS.

Motors are numbered 1..6 (DESIGN 2). Bad input raises ValueError before anything is sent.
Must not: open links or print.
"""
from __future__ import annotations

import math

from ground import action, param
from ground.connection import Connection
from mqshared.mavlink_ids import SIM_COMPONENT, mavlink
from mqshared.names import motor_loss_param, motor_loss_time_param, motor_timed_loss_param

MOTORS = range(1, 7)
NO_SCHEDULE_S = -1.0
_REAL32 = mavlink.MAV_PARAM_TYPE_REAL32


def check_motor(motor: int) -> int:
    if motor not in MOTORS:
        raise ValueError(f"motor {motor}: expected 1..6 (1 left, 2 back, 3 right, 4 front, 5/6 coaxial)")
    return motor


def check_beta(beta: float) -> float:
    if not (math.isfinite(beta) and 0.0 <= beta <= 1.0):
        raise ValueError(f"loss {beta!r}: expected a number in [0, 1] (0 healthy, 1 rotor lost)")
    return float(beta)


def _inject(conn: Connection, failure_type: int, instance: int) -> None:
    action.command(conn, mavlink.MAV_CMD_INJECT_FAILURE,
                   (float(mavlink.FAILURE_UNIT_SYSTEM_MOTOR), float(failure_type), float(instance)),
                   component=SIM_COMPONENT)


def motor_off(conn: Connection, motor: int) -> None:
    """Total loss of ``motor`` now (beta = 1)."""
    _inject(conn, mavlink.FAILURE_TYPE_OFF, check_motor(motor))


def set_loss(conn: Connection, motor: int, beta: float) -> None:
    """Partial loss of ``motor`` now."""
    param.set_param(conn, motor_loss_param(check_motor(motor)), check_beta(beta), SIM_COMPONENT, _REAL32)


def schedule(conn: Connection, motor: int, beta: float, at_s: float) -> None:
    """Loss ``beta`` of ``motor`` at sim time ``at_s``: the value first, then the time that arms it."""
    check_motor(motor)
    check_beta(beta)
    if not (math.isfinite(at_s) and at_s >= 0.0):
        raise ValueError(f"fault time {at_s!r}: expected sim seconds >= 0")
    param.set_param(conn, motor_timed_loss_param(motor), beta, SIM_COMPONENT, _REAL32)
    param.set_param(conn, motor_loss_time_param(motor), at_s, SIM_COMPONENT, _REAL32)


def clear(conn: Connection, motor: int | None = None) -> None:
    """Heal ``motor`` (None = all) now and cancel its scheduled fault."""
    targets = MOTORS if motor is None else (check_motor(motor),)
    _inject(conn, mavlink.FAILURE_TYPE_OK, 0 if motor is None else motor)
    for m in targets:
        param.set_param(conn, motor_loss_time_param(m), NO_SCHEDULE_S, SIM_COMPONENT, _REAL32)


def losses(conn: Connection) -> dict[int, float]:
    """The sim's beta per motor now (SIM_MOTn_LOSS)."""
    return {m: param.get_param(conn, motor_loss_param(m), SIM_COMPONENT).value for m in MOTORS}
