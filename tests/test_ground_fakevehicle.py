"""A scripted fake vehicle (autopilot component 1 + sim component 25) on loopback, for ground tests.

It speaks the vehicle's MAVLink contract (docs/architecture.md, ground.md) just far
enough for the ground station: heartbeats in the PX4 mode layout, telemetry, the
command, parameter and mission protocols, and a pretend flight that walks the
mission items. Other ground test files import FakeVehicle from here.
"""
import math
import socket
import threading
import time

import pytest

from mqshared.statustext import StatusText
from ground import modes
from mqshared.mavlink_ids import SIM_COMPONENT, mavlink
from mqshared.param_protocol import ParamService
from mqshared.params import ParamSpec, ParamStore

LAT_E7, LON_E7, ALT_MM = 357058000, 45419000, 470000


def vehicle_params():
    return ParamStore([ParamSpec("MIS_TAKEOFF_ALT", 2.5, 0.5, 100.0, "m"),
                       ParamSpec("NAV_ACC_RAD", 1.0, 0.05, 10.0, "m"),
                       ParamSpec("COM_DL_LOSS_T", 10, 1, 120, "s", is_int=True)])


def sim_params():
    specs = []
    for m in range(1, 7):
        specs += [ParamSpec(f"SIM_MOT{m}_LOSS", 0.0, 0.0, 1.0), ParamSpec(f"SIM_MOT{m}_TLOSS", 0.0, 0.0, 1.0),
                  ParamSpec(f"SIM_MOT{m}_AT_S", -1.0, -1.0, 1e6, "s")]
    return ParamStore(specs)


class FakeVehicle:
    """Runs in a thread. ``gcs`` = (host, port) to push telemetry to (udpin tests), else it answers
    whoever talks to it (``port`` is its listening port, like the vehicle's 14580)."""

    def __init__(self, gcs=None, refuse_arm=None, answer_commands=True, step_s=0.05,
                 drop_counts=0, legacy_requests=False, reject_seq=None, disarm_at_seq=None):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.01)
        self.port = self.sock.getsockname()[1]
        self.peer = gcs
        self.ap = mavlink.MAVLink(None, 1, 1)
        self.sim = mavlink.MAVLink(None, 1, SIM_COMPONENT)
        self.parser = mavlink.MAVLink(None)
        self.parser.robust_parsing = True
        self.refuse_arm = refuse_arm
        self.drop_counts = drop_counts            # ignore this many MISSION_COUNTs (lost packets)
        self.legacy_requests = legacy_requests    # ask with MISSION_REQUEST instead of _INT
        self.reject_seq = reject_seq              # refuse this item with MAV_MISSION_INVALID_PARAM4
        self.disarm_at_seq = disarm_at_seq        # a failsafe disarm when the mission gets there
        self.chunker = StatusText()
        self.answer_commands = answer_commands
        self.step_s = step_s
        self.vparams = ParamService(vehicle_params(), 1, 1)
        self.sparams = ParamService(sim_params(), 1, SIM_COMPONENT)
        self.armed = False
        self.custom_mode = modes.encode(modes.MAIN_AUTO, modes.SUB_LOITER)
        self.mission, self.upload, self.upload_n = [], [], 0
        self.seq, self.state = 0, mavlink.MISSION_STATE_NOT_STARTED
        self.announced = False          # a HEARTBEAT has shown the mission running: walk it
        self.received = []
        self._received_more = threading.Condition()     # the test waits on it for what has no reply
        self.t0 = time.monotonic()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    # ---- plumbing -----------------------------------------------------------------------
    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(timeout=2)
        self.sock.close()

    def ms(self):
        return int((time.monotonic() - self.t0) * 1000)

    def send(self, msg, comp=1):
        if self.peer is not None:
            self.sock.sendto(msg.pack(self.sim if comp == SIM_COMPONENT else self.ap), self.peer)

    def text(self, text, comp=1):
        for msg in self.chunker.build(text, mavlink.MAV_SEVERITY_WARNING):   # 50-character chunks
            self.send(msg, comp)

    def _run(self):
        next_hb = next_tel = 0.0
        next_step = time.monotonic()
        while not self._stop.is_set():
            try:
                data, addr = self.sock.recvfrom(4096)
                self.peer = addr
                for msg in self.parser.parse_buffer(data) or []:
                    if msg.get_type() != "BAD_DATA":
                        with self._received_more:
                            self.received.append(msg)
                            self._received_more.notify_all()
                        self._handle(msg)
            except socket.timeout:
                pass
            now = time.monotonic()
            if now >= next_hb:
                next_hb = now + 0.2
                self._heartbeats()
            if now >= next_tel:
                next_tel = now + 0.05
                self._telemetry()
            if now >= next_step:
                next_step = now + self.step_s
                self._fly()

    # ---- streams ------------------------------------------------------------------------
    def _heartbeats(self):
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (mavlink.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0)
        self.send(mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_HEXAROTOR, mavlink.MAV_AUTOPILOT_GENERIC,
                                                    base, self.custom_mode, mavlink.MAV_STATE_ACTIVE, 3))
        self.announced = self.armed and modes.is_mission(base, self.custom_mode)
        self.send(mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_GENERIC, mavlink.MAV_AUTOPILOT_INVALID,
                                                    0, 0, mavlink.MAV_STATE_ACTIVE, 3), SIM_COMPONENT)
        self.send(mavlink.MAVLink_home_position_message(LAT_E7, LON_E7, ALT_MM, 0, 0, 0, [1, 0, 0, 0], 0, 0, 0))
        self.send(mavlink.MAVLink_mission_current_message(self.seq, len(self.mission), self.state, 0))
        landed = mavlink.MAV_LANDED_STATE_IN_AIR if self.armed else mavlink.MAV_LANDED_STATE_ON_GROUND
        self.send(mavlink.MAVLink_extended_sys_state_message(0, landed))

    def _telemetry(self):
        t = self.ms()
        alt = 3.0 if self.armed else 0.0
        self.send(mavlink.MAVLink_attitude_message(t, 0.01, -0.02, 0.2, 0, 0, 0))
        self.send(mavlink.MAVLink_local_position_ned_message(t, 1.0, 2.0, -alt, 0, 0, 0))
        self.send(mavlink.MAVLink_position_target_local_ned_message(t, mavlink.MAV_FRAME_LOCAL_NED, 0,
                                                                    1.0, 2.0, -alt, 0, 0, 0, 0, 0, 0, 0.2, 0))
        pwm = [1500 if self.armed else 1000] * 6 + [0] * 10
        self.send(mavlink.MAVLink_servo_output_raw_message(t * 1000 % 2 ** 32, 0, *pwm))
        self.send(mavlink.MAVLink_hil_state_quaternion_message(
            t * 1000, [1, 0, 0, 0], 0, 0, 0, LAT_E7, LON_E7, ALT_MM + int(alt * 1000), 0, 0, 0, 0, 0, 0, 0, 0),
            SIM_COMPONENT)

    def _fly(self):
        if not (self.announced and self.armed
                and modes.is_mission(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, self.custom_mode)):
            return
        if self.seq == self.disarm_at_seq:
            self.armed = False
            self.text("failsafe: HIL link lost, disarmed")
            return
        if self.seq < len(self.mission):
            self.state = mavlink.MISSION_STATE_ACTIVE
            self.send(mavlink.MAVLink_mission_item_reached_message(self.seq))
            if self.seq == len(self.mission) - 1 and self.mission[-1].command == mavlink.MAV_CMD_NAV_LAND:
                self.armed = False
                self.text("landed, disarmed")
            else:
                self.seq += 1
            self.send(mavlink.MAVLink_mission_current_message(self.seq, len(self.mission), self.state, 0))
        else:
            self.state = mavlink.MISSION_STATE_COMPLETE
            self.custom_mode = modes.encode(modes.MAIN_AUTO, modes.SUB_LOITER)

    # ---- services -----------------------------------------------------------------------
    def _ack(self, cmd, result, comp=1):
        self.send(mavlink.MAVLink_command_ack_message(cmd, result, 0, 0, 255, 190), comp)

    def _handle(self, msg):
        kind = msg.get_type()
        for service, comp in ((self.vparams, 1), (self.sparams, SIM_COMPONENT)):
            if service.handles(msg):
                reply = service.handle(msg)
                if reply.refusal and kind == "PARAM_SET":
                    self.text(reply.refusal, comp)
                for out in reply.messages:
                    self.send(out, comp)
        if kind == "COMMAND_LONG" and self.answer_commands:
            self._command(msg)
        elif kind.startswith("MISSION_") and getattr(msg, "target_component", 1) in (0, 1):
            self._mission(msg)

    def _command(self, msg):
        A = mavlink
        if msg.target_component == SIM_COMPONENT:
            if msg.command == A.MAV_CMD_INJECT_FAILURE and 0 <= msg.param3 <= 6:
                beta = 1.0 if msg.param2 == A.FAILURE_TYPE_OFF else 0.0
                for m in ([int(msg.param3)] if msg.param3 else range(1, 7)):
                    self.sparams.store.set(f"SIM_MOT{m}_LOSS", beta)
                self._ack(msg.command, A.MAV_RESULT_ACCEPTED, SIM_COMPONENT)
            else:
                self.text("bad fault command", SIM_COMPONENT)
                self._ack(msg.command, A.MAV_RESULT_DENIED, SIM_COMPONENT)
            return
        if msg.command == A.MAV_CMD_COMPONENT_ARM_DISARM:
            if msg.param1 == 1 and self.refuse_arm:
                self.text(self.refuse_arm)
                self._ack(msg.command, A.MAV_RESULT_DENIED)
                return
            self.armed = msg.param1 == 1
        elif msg.command == A.MAV_CMD_DO_SET_MODE:
            self.custom_mode = modes.encode(int(msg.param2), int(msg.param3))
        elif msg.command not in (A.MAV_CMD_NAV_TAKEOFF, A.MAV_CMD_NAV_LAND, A.MAV_CMD_NAV_RETURN_TO_LAUNCH):
            self._ack(msg.command, A.MAV_RESULT_UNSUPPORTED)
            return
        self._ack(msg.command, A.MAV_RESULT_ACCEPTED)

    def _request(self, seq):
        make = mavlink.MAVLink_mission_request_message if self.legacy_requests else \
            mavlink.MAVLink_mission_request_int_message
        self.send(make(255, 190, seq, 0))

    def _mission(self, msg):
        A, kind = mavlink, msg.get_type()
        if kind == "MISSION_COUNT":
            if self.drop_counts > 0:
                self.drop_counts -= 1
                return
            self.upload, self.upload_n = [], msg.count
            if msg.count == 0:
                self.mission = []
                self.send(A.MAVLink_mission_ack_message(255, 190, A.MAV_MISSION_ACCEPTED, 0))
            else:
                self._request(0)
        elif kind == "MISSION_ITEM_INT" and msg.seq == len(self.upload) < self.upload_n:
            if msg.seq == self.reject_seq:
                self.text(f"mission item {msg.seq}: param4 yaw out of range")
                self.send(A.MAVLink_mission_ack_message(255, 190, A.MAV_MISSION_INVALID_PARAM4, 0))
                return
            self.upload.append(msg)
            if len(self.upload) == self.upload_n:
                self.mission, self.seq, self.state = list(self.upload), 0, A.MISSION_STATE_NOT_STARTED
                self.send(A.MAVLink_mission_ack_message(255, 190, A.MAV_MISSION_ACCEPTED, 0))
            else:
                self._request(len(self.upload))
        elif kind == "MISSION_REQUEST_LIST":
            self.send(A.MAVLink_mission_count_message(255, 190, len(self.mission), 0))
        elif kind == "MISSION_REQUEST_INT" and msg.seq < len(self.mission):
            it = self.mission[msg.seq]
            self.send(A.MAVLink_mission_item_int_message(
                255, 190, it.seq, it.frame, it.command, it.current, it.autocontinue, it.param1, it.param2,
                it.param3, it.param4, it.x, it.y, it.z, 0))
        elif kind == "MISSION_CLEAR_ALL":
            self.mission = []
            self.send(A.MAVLink_mission_ack_message(255, 190, A.MAV_MISSION_ACCEPTED, 0))

    def got(self, kind):
        return [m for m in list(self.received) if m.get_type() == kind]

    def wait_got(self, kind, count, timeout_s=5.0):
        """The first ``count`` messages of ``kind`` once received (for messages the fake never answers)."""
        with self._received_more:
            arrived = self._received_more.wait_for(lambda: len(self.got(kind)) >= count, timeout_s)
        assert arrived, f"the fake vehicle got {len(self.got(kind))} {kind}, not {count}"
        return self.got(kind)[:count]


@pytest.mark.timeout(10)
def test_fake_vehicle_answers_a_raw_client():
    with FakeVehicle() as fake:
        client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        client.settimeout(2)
        gcs = mavlink.MAVLink(None, 255, 190)
        client.sendto(mavlink.MAVLink_param_request_list_message(1, 0).pack(gcs), ("127.0.0.1", fake.port))
        parser, names = mavlink.MAVLink(None), set()
        deadline = time.monotonic() + 3
        while len(names) < 21 and time.monotonic() < deadline:
            for msg in parser.parse_buffer(client.recv(4096)) or []:
                if msg.get_type() == "PARAM_VALUE":
                    names.add((msg.get_srcComponent(), msg.param_id))
        client.close()
    assert len(names) == 3 + 18 and math.isfinite(fake.ms())
