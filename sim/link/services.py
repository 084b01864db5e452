"""The sim component's MAVLink services: fault commands, parameters, status text.

Owns: answering messages addressed to the sim component (no sockets; the HIL
loop feeds messages in and sends what comes back):
- MAV_CMD_INJECT_FAILURE in COMMAND_LONG or COMMAND_INT (common.xml): param1
  FAILURE_UNIT, param2 FAILURE_TYPE, param3 instance 1..6 or 0 = all.
  FAILURE_UNIT_SYSTEM_MOTOR with FAILURE_TYPE_OFF sets beta = 1 (total loss),
  FAILURE_TYPE_OK beta = 0. FAILURE_UNIT_SENSOR_GPS / _MAG / _BARO / _ACCEL / _GYRO
  (instance 0 or 1: one of each) set SIM_<UNIT>_FAIL to the FAILURE_TYPE, where the
  sensors model it (sim/sensors.py SUPPORTED); WRONG uses the SIM_* magnitudes. A value that is not a finite integer of its enum
  (or instance outside 0..6) -> MAV_RESULT_DENIED; a valid unit or type we do
  not simulate -> MAV_RESULT_UNSUPPORTED. Refusals change nothing and come with
  a STATUSTEXT giving the reason. The newer param4 instance bitmask (used when
  param3 is NaN) is not supported: NaN in param3 is refused.
  Any other command addressed to the sim -> MAV_RESULT_UNSUPPORTED.
  COMMAND_ACK goes to the sender (target_system/component = its ids).
- PARAM_REQUEST_LIST/READ/SET through mqshared.param_protocol.ParamService
  (the parameters are sim/simulation.py's). A refused PARAM_SET gets the
  unchanged PARAM_VALUE plus a STATUSTEXT. Every change not caused by a
  PARAM_SET (schedule, command, timed slot) is broadcast as PARAM_VALUE.
- STATUSTEXT for the simulation's notices (MAV_SEVERITY_NOTICE; a crash is
  MAV_SEVERITY_CRITICAL), split into 50-character chunks (id, chunk_seq).
"""
from __future__ import annotations

import math

from mqshared.airframe import N_ROTORS
from mqshared.mavlink_ids import mavlink
from mqshared.param_protocol import ParamService
from mqshared.names import motor_loss_param
from mqshared.statustext import StatusText
from sim.simulation import FAIL_PARAM, Simulation

_SEVERITY = {"notice": mavlink.MAV_SEVERITY_NOTICE, "warning": mavlink.MAV_SEVERITY_WARNING,
             "critical": mavlink.MAV_SEVERITY_CRITICAL}
_COMMANDS = (mavlink.MAVLINK_MSG_ID_COMMAND_LONG, mavlink.MAVLINK_MSG_ID_COMMAND_INT)
_LOSS_OF_TYPE = {mavlink.FAILURE_TYPE_OFF: 1.0, mavlink.FAILURE_TYPE_OK: 0.0}
_SENSOR_OF_UNIT = {mavlink.FAILURE_UNIT_SENSOR_GPS: "gps", mavlink.FAILURE_UNIT_SENSOR_MAG: "mag",
                   mavlink.FAILURE_UNIT_SENSOR_BARO: "baro", mavlink.FAILURE_UNIT_SENSOR_ACCEL: "accel",
                   mavlink.FAILURE_UNIT_SENSOR_GYRO: "gyro"}


def _enum_member(value: float, enum: str) -> int | None:
    if not (math.isfinite(value) and value == int(value)):
        return None
    entry = mavlink.enums[enum].get(int(value))
    # pymavlink lists each enum's <NAME>_ENUM_END marker as a member: not a real value
    return int(value) if entry is not None and not entry.name.endswith("_ENUM_END") else None


class SimServices:
    def __init__(self, sim: Simulation, system_id: int, component_id: int):
        self.sim = sim
        self.system_id = system_id
        self.component_id = component_id
        self.param_service = ParamService(sim.params, system_id, component_id)
        self._changed: list[str] = []
        self._texts = StatusText()
        sim.params.on_change(lambda name, value: self._changed.append(name))

    def addressed_to_me(self, msg) -> bool:
        return (getattr(msg, "target_system", None) in (0, self.system_id)
                and getattr(msg, "target_component", None) == self.component_id)

    def handle(self, msg) -> list:
        """The replies to one received message (empty if it is not for the sim)."""
        if self.param_service.handles(msg):
            before = len(self._changed)
            reply = self.param_service.handle(msg)
            # the PARAM_SET reply already carries the new value: no second broadcast
            del self._changed[before:]
            out = list(reply.messages)
            # A broadcast read or write of another component's parameter (the autopilot's
            # AT_*, say) is not ours to complain about; a refused write of ours is.
            if reply.refusal is not None and (reply.messages or msg.target_component == self.component_id):
                out += self.statustext("warning", f"sim: {reply.refusal}")
            return out
        if msg.get_msgId() in _COMMANDS and self.addressed_to_me(msg):
            return self._command(msg)
        return []

    def pending(self) -> list:
        """PARAM_VALUE for parameters changed since the last call, STATUSTEXT for notices."""
        if not self._changed and not self.sim.notices:
            return []
        out = [self.param_service.value_message(name) for name in dict.fromkeys(self._changed)]
        self._changed.clear()
        for level, text in self.sim.notices:
            out += self.statustext(level, text)
        self.sim.notices.clear()
        return out

    def statustext(self, level: str, text: str) -> list:
        return self._texts.build(text, _SEVERITY[level])

    def _command(self, msg) -> list:
        if msg.command != mavlink.MAV_CMD_INJECT_FAILURE:
            name = mavlink.enums["MAV_CMD"].get(msg.command)
            return self._ack(msg, mavlink.MAV_RESULT_UNSUPPORTED,
                             f"sim: command {name.name if name else msg.command} not supported")
        result, reason = self._inject_failure(msg.param1, msg.param2, msg.param3)
        return self._ack(msg, result, reason)

    def _inject_failure(self, unit_value: float, type_value: float, instance_value: float):
        unit = _enum_member(unit_value, "FAILURE_UNIT")
        ftype = _enum_member(type_value, "FAILURE_TYPE")
        if unit is None:
            return mavlink.MAV_RESULT_DENIED, f"sim: inject failure: unit {unit_value:g} is not a FAILURE_UNIT"
        if ftype is None:
            return mavlink.MAV_RESULT_DENIED, f"sim: inject failure: type {type_value:g} is not a FAILURE_TYPE"
        if not (math.isfinite(instance_value) and instance_value == int(instance_value)
                and 0 <= instance_value <= N_ROTORS):
            return mavlink.MAV_RESULT_DENIED, f"sim: inject failure: instance {instance_value:g} not in 0..{N_ROTORS}"
        if unit in _SENSOR_OF_UNIT:
            if instance_value > 1:
                return (mavlink.MAV_RESULT_DENIED,
                        f"sim: inject failure: instance {instance_value:g}: one {_SENSOR_OF_UNIT[unit]} (0 or 1)")
            reason = self.sim.params.set(FAIL_PARAM[_SENSOR_OF_UNIT[unit]], ftype)
            if reason is not None:
                return mavlink.MAV_RESULT_UNSUPPORTED, f"sim: inject failure: {reason}"
            return mavlink.MAV_RESULT_ACCEPTED, None
        if unit != mavlink.FAILURE_UNIT_SYSTEM_MOTOR:
            return (mavlink.MAV_RESULT_UNSUPPORTED,
                    f"sim: inject failure: {mavlink.enums['FAILURE_UNIT'][unit].name} not simulated")
        if ftype not in _LOSS_OF_TYPE:
            return (mavlink.MAV_RESULT_UNSUPPORTED,
                    f"sim: inject failure: {mavlink.enums['FAILURE_TYPE'][ftype].name} not simulated")
        motors = range(1, N_ROTORS + 1) if instance_value == 0 else (int(instance_value),)
        for motor in motors:
            self.sim.params.set(motor_loss_param(motor), _LOSS_OF_TYPE[ftype])
        return mavlink.MAV_RESULT_ACCEPTED, None

    def _ack(self, msg, result: int, reason: str | None) -> list:
        out = [mavlink.MAVLink_command_ack_message(msg.command, result, 0, 0,
                                                   msg.get_srcSystem(), msg.get_srcComponent())]
        if reason is not None:
            out += self.statustext("warning", reason)
        return out
