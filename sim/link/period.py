"""The sim's side of one lockstep period, without sockets or clocks.

Owns: what the sim sends per period and how it applies the answer, for every
transport (sim/link/hil.py over UDP, mqharness/ in one process):
1. ``pending()``: PARAM_VALUE / STATUSTEXT frames the sim's services have
   waiting (each its own datagram, sent before the period's);
2. ``period_datagram()``: HIL_SENSOR (+ HIL_GPS when due) + HIL_STATE_QUATERNION
   (+ the sim's HEARTBEAT, 1 Hz of sim time, MAV_AUTOPILOT_INVALID) in one
   datagram stamped with sim time;
3. ``serve(msgs)``: the replies to messages from the vehicle (commands, parameters);
4. ``apply(controls, mode)``: the answer's rotor commands, then the period's physics.
Every frame is packed with one MAVLink object (``mav``), so the sequence numbers
are the same whichever transport carries them.
"""
from __future__ import annotations

from mqshared.mavlink_ids import MAVLINK_VERSION, mavlink
from sim.link.codec import Encoder
from sim.link.services import SimServices
from sim.simulation import Simulation

_HEARTBEAT_PERIOD_USEC = 1_000_000
_ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED


def from_autopilot(msg) -> bool:
    """A HEARTBEAT from an autopilot (not a ground tool or another sim)."""
    return (msg.get_msgId() == mavlink.MAVLINK_MSG_ID_HEARTBEAT
            and msg.autopilot != mavlink.MAV_AUTOPILOT_INVALID)


class SimPeriod:
    def __init__(self, sim: Simulation, mav):
        self.sim = sim
        self.mav = mav
        self.encoder = Encoder(mav)
        self.services = SimServices(sim, mav.srcSystem, mav.srcComponent)
        self._next_heartbeat_usec = 0
        self._heartbeat = mavlink.MAVLink_heartbeat_message(
            mavlink.MAV_TYPE_GENERIC, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE, MAVLINK_VERSION)

    def pack(self, msg) -> bytes:
        """``msg`` framed with the sim's ids and next sequence number."""
        data = msg.pack(self.mav)
        self.mav.seq = (self.mav.seq + 1) % 256
        return data

    def pending(self) -> list[bytes]:
        return [self.pack(m) for m in self.services.pending()]

    def period_datagram(self) -> tuple[int, bytes]:
        """(time_usec, datagram) of this period's sensor data."""
        sim, enc = self.sim, self.encoder
        truth, reading, gps = sim.sense()
        t_usec = reading.time_usec
        parts = [enc.hil_sensor(reading)]
        if gps is not None:
            parts.append(enc.hil_gps(gps))
        parts.append(enc.hil_state_quaternion(t_usec, truth, *sim.sensors.truth_geodetic(truth)))
        if t_usec >= self._next_heartbeat_usec:
            self._next_heartbeat_usec += _HEARTBEAT_PERIOD_USEC
            parts.append(self.pack(self._heartbeat))
        return t_usec, b"".join(parts)

    def serve(self, msgs) -> list[bytes]:
        """The framed replies to messages from the vehicle (HEARTBEATs need none)."""
        return [self.pack(reply) for msg in msgs if msg.get_msgId() != mavlink.MAVLINK_MSG_ID_HEARTBEAT
                for reply in self.services.handle(msg)]

    def apply(self, controls, mode: int) -> None:
        sim = self.sim
        sim.advance(sim.command_from_controls(controls[:6], bool(mode & _ARMED)))
