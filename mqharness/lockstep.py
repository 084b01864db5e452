"""In-process lockstep: the sim and the vehicle in one process, the same MAVLink bytes, no sockets.

Owns: one lockstep period between a Simulation and a Vehicle, byte for byte what
the UDP pair exchanges: the sim's waiting frames and the period's datagram
(sim/link/period.py, as sim/link/hil.py sends them) go to
Vehicle.on_hil_datagram in that order; its HIL_ACTUATOR_CONTROLS answer is
decoded by the sim's codec and applied; frames the vehicle has for the sim
(HEARTBEATs, routed commands and parameters) are served by the sim's services
and their replies handed back to the vehicle. Wall time is the caller's number.
Must not: open sockets, read clocks or print (mqharness/run.py does).
"""
from __future__ import annotations

from autopilot.vehicle import Outbox, Vehicle
from mqshared.mavlink_ids import SIM_COMPONENT, SYSTEM_ID, mavlink
from mqshared.udp_link import parse_datagram
from sim.link.codec import split_actuator_controls
from sim.link.period import SimPeriod
from sim.simulation import Simulation


class LockstepError(RuntimeError):
    """The vehicle did not answer a HIL_SENSOR with exactly its HIL_ACTUATOR_CONTROLS."""


def _merge(box: Outbox, more: Outbox) -> None:
    box.hil += more.hil
    box.gcs += more.gcs
    box.log += more.log


def _joined(boxes: list[Outbox]) -> Outbox:
    """One Outbox with the frames and notices of ``boxes``, in order (most periods: one box)."""
    box = boxes[0]
    for more in boxes[1:]:
        _merge(box, more)
    return box


class LockstepPair:
    def __init__(self, sim: Simulation, vehicle: Vehicle):
        self.sim = sim
        self.vehicle = vehicle
        self.period = SimPeriod(sim, mavlink.MAVLink(None, SYSTEM_ID, SIM_COMPONENT))
        self._parser = mavlink.MAVLink(None, SYSTEM_ID, SIM_COMPONENT)
        self._parser.robust_parsing = True
        self.last_datagram = b""
        self.last_answer = b""

    def step(self, now_wall_s: float) -> Outbox:
        """One period; the vehicle's frames for the ground and its notices (nothing left for the sim)."""
        vehicle, period = self.vehicle, self.period
        boxes = [vehicle.on_hil_datagram(frame, now_wall_s) for frame in period.pending()]
        t_usec, data = period.period_datagram()
        self.last_datagram = data
        answers: list[bytes] = []
        boxes.append(vehicle.on_hil_datagram(data, now_wall_s, answers.append))
        if len(answers) != 1:
            raise LockstepError(f"t = {t_usec * 1e-6:.3f} s: {len(answers)} answers to one HIL_SENSOR")
        found, _ = split_actuator_controls(answers[0])
        if len(found) != 1 or found[0][0] != t_usec:
            raise LockstepError(f"t = {t_usec * 1e-6:.3f} s: the answer is not its HIL_ACTUATOR_CONTROLS")
        self.last_answer = answers[0]
        _, _, controls, mode = found[0]
        period.apply(controls, mode)
        return self.to_sim(_joined(boxes), now_wall_s)

    def to_sim(self, box: Outbox, now_wall_s: float) -> Outbox:
        """Deliver ``box.hil`` to the sim and the sim's replies to the vehicle, until none are left;
        returns ``box`` with its ground frames and notices (and the replies' ones) and hil empty."""
        while box.hil:
            frames, box.hil = box.hil, []
            for frame in frames:
                for reply in self.period.serve(parse_datagram(self._parser, frame)[0]):
                    _merge(box, self.vehicle.on_hil_datagram(reply, now_wall_s))
        return box
