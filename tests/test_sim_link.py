"""The HIL link over real loopback UDP: lockstep hover, fault commands and params, stall, seeds, garbage."""
import io
import math
import queue
import threading
import time

import pytest

from mqshared.airframe import load_airframe
from mqshared.mavlink_ids import GCS_COMPONENT, GCS_SYSTEM_ID, SIM_COMPONENT, SYSTEM_ID, mavlink
from mqshared.udp_link import UdpLink
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import load_sim_config
from sim.link.hil import HilServer
from sim.physics import hover_speeds

AF = load_airframe(DEFAULT_AIRFRAME)
CONFIG = load_sim_config(DEFAULT_CONFIG)
HOVER = hover_speeds(AF)
W_MAX = AF.rotors.speed_max_rad_s
ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
LOCKSTEP = mavlink.HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP


class SimThread:
    """The sim's HilServer on an ephemeral port, in a thread, with its stdout captured."""

    def __init__(self, duration_s, timeout_s=1.0, seed=None, noise=False, **build):
        self.sim = build_simulation(CONFIG, AF, seed=seed, noise=noise, **build)
        self.link = UdpLink(system_id=SYSTEM_ID, component_id=SIM_COMPONENT)
        self.out = io.StringIO()
        self.server = HilServer(self.sim, self.link, timeout_s=timeout_s, speedup=0.0,
                                duration_s=duration_s, out=self.out)
        self.summary = None
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        self.summary = self.server.run()

    def stop(self, timeout_s=10.0):
        self.server.request_stop()
        self.thread.join(timeout_s)
        assert not self.thread.is_alive(), "sim thread did not stop"
        self.link.close()
        return self.summary


class FakeAutopilot:
    """Answers every HIL_SENSOR; ``law(state) -> normalised controls`` decides what."""

    def __init__(self, sim_address, law=None, pause=None):
        self.link = UdpLink(peer=sim_address, system_id=SYSTEM_ID, component_id=mavlink.MAV_COMP_ID_AUTOPILOT1)
        self.law = law or (lambda state: [0.0] * 16)
        self.pause = pause              # (t_usec, seconds): stop answering once for that long
        self.sensor_times = []
        self.answers = 0
        self.datagrams = []
        self.inbox = queue.Queue()
        self.outbox = queue.Queue()
        self.state = {}
        self.counts = {}
        self.altitudes = []
        self.sim_heartbeats = []
        self.done = threading.Event()
        self.streaming = threading.Event()      # set with the first HIL_SENSOR
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        hb = mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_HEXAROTOR, mavlink.MAV_AUTOPILOT_GENERIC,
                                               ARMED, 0, mavlink.MAV_STATE_ACTIVE, 3)
        quiet_since = time.monotonic()
        while not self.done.is_set() and time.monotonic() - quiet_since < 3.0:
            if not self.sensor_times:
                self.link.send(hb)
            while not self.outbox.empty():
                self.link.send_bytes(self.outbox.get())
            for data, _ in self.link.recv_datagrams(0.1):
                quiet_since = time.monotonic()
                self.datagrams.append(data)
                t_sensor = None
                for msg in self.link.parse(data):
                    kind = msg.get_type()
                    self.counts[kind] = self.counts.get(kind, 0) + 1
                    if kind == "HEARTBEAT":
                        self.sim_heartbeats.append((msg.get_srcSystem(), msg.get_srcComponent(), msg.autopilot))
                    if kind == "HIL_SENSOR":
                        t_sensor = msg.time_usec
                        self.sensor_times.append(t_sensor)
                        self.streaming.set()
                    elif kind == "HIL_STATE_QUATERNION":
                        self.state = msg
                        self.altitudes.append((msg.time_usec, msg.alt * 1e-3 - CONFIG.home.alt_m))
                    elif kind not in ("HIL_GPS", "HEARTBEAT"):
                        self.inbox.put(msg)
                if t_sensor is not None:
                    if self.pause and t_sensor >= self.pause[0]:
                        time.sleep(self.pause[1])
                        self.pause = None
                        continue
                    controls = self.law(self.state)
                    self.link.send(mavlink.MAVLink_hil_actuator_controls_message(t_sensor, controls, ARMED, LOCKSTEP))
                    self.answers += 1

    def send_as_gcs(self, msg):
        """Pack ``msg`` as if routed from the ground station (sysid 255, MISSIONPLANNER)."""
        mav = mavlink.MAVLink(None, GCS_SYSTEM_ID, GCS_COMPONENT)
        self.outbox.put(msg.pack(mav))

    def expect(self, kind, timeout_s=3.0, where=lambda m: True):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                msg = self.inbox.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                break
            if msg.get_type() == kind and where(msg):
                return msg
        raise AssertionError(f"no {kind} within {timeout_s} s")

    def wait_streaming(self, timeout_s=5.0):
        assert self.streaming.wait(timeout_s), "the sim never started streaming"

    def stop(self):
        """Stop and join the thread: what it recorded may be read only after this."""
        self.done.set()
        self.thread.join(5.0)
        assert not self.thread.is_alive(), "fake autopilot thread did not stop"
        self.link.close()


def hover_law(alt_ref_m, home_alt_m=CONFIG.home.alt_m):
    """PD on altitude from the truth message, all rotors scaled alike (no torques)."""
    m, g = AF.mass_kg, AF.gravity_m_s2

    def law(state):
        if not state:
            return [0.0] * 16
        h = state.alt * 1e-3 - home_alt_m
        h_dot = -state.vz * 1e-2
        thrust = m * (g + 4.0 * (alt_ref_m - h) - 3.0 * h_dot)
        scale = math.sqrt(max(thrust, 0.0) / (m * g))
        return [min(1.0, w * scale / w_max) for w, w_max in zip(HOVER, W_MAX)] + [0.0] * 10
    return law


@pytest.mark.timeout(60)
def test_lockstep_hover_holds_altitude_and_steps_exactly_4_ms():
    sim = SimThread(duration_s=8.0)
    ap = FakeAutopilot(sim.link.local_address, law=hover_law(2.0))
    try:
        sim.thread.join(30.0)
        summary = sim.summary
    finally:
        ap.stop()
        sim.stop()
    times = ap.sensor_times
    assert summary is not None and not summary.crashed
    assert summary.time_s == pytest.approx(8.0) and summary.resends == 0 and summary.stale_controls == 0
    assert len(times) == 2000 and ap.answers == 2000
    assert all(b - a == 4000 for a, b in zip(times, times[1:])) and times[0] == 0
    # GPS at 10 Hz, truth with every HIL_SENSOR, the sim's heartbeat at 1 Hz of sim time
    assert ap.counts["HIL_GPS"] == 80 and ap.counts["HIL_STATE_QUATERNION"] == 2000
    assert ap.sim_heartbeats == [(SYSTEM_ID, SIM_COMPONENT, mavlink.MAV_AUTOPILOT_INVALID)] * 8
    # it took off from the ground and holds 2 m: within 2 cm over the last 3 s
    assert ap.altitudes[0] == (0, 0.0)
    held = [alt for t, alt in ap.altitudes if t >= 5_000_000]
    assert len(held) == 750 and max(abs(alt - 2.0) for alt in held) < 0.02
    assert "lockstep from t=0.000 s" in sim.out.getvalue()
    assert "real-time factor" in sim.out.getvalue().splitlines()[-1]


def inject(motor_type, instance, unit=mavlink.FAILURE_UNIT_SYSTEM_MOTOR, as_int=False):
    if as_int:
        return mavlink.MAVLink_command_int_message(SYSTEM_ID, SIM_COMPONENT, 0, mavlink.MAV_CMD_INJECT_FAILURE,
                                                   0, 0, unit, motor_type, instance, 0, 0, 0, 0)
    return mavlink.MAVLink_command_long_message(SYSTEM_ID, SIM_COMPONENT, mavlink.MAV_CMD_INJECT_FAILURE, 0,
                                                unit, motor_type, instance, 0, 0, 0, 0)


def param_set(name, value):
    return mavlink.MAVLink_param_set_message(SYSTEM_ID, SIM_COMPONENT, name.encode(), value,
                                             mavlink.MAV_PARAM_TYPE_REAL32)


@pytest.mark.timeout(60)
def test_fault_commands_and_params_over_udp():
    sim = SimThread(duration_s=600.0)
    ap = FakeAutopilot(sim.link.local_address)
    plant = sim.sim.plant
    try:
        ap.wait_streaming()
        ack = lambda: ap.expect("COMMAND_ACK")  # noqa: E731
        ap.send_as_gcs(inject(mavlink.FAILURE_TYPE_OFF, 2))
        a = ack()
        assert a.result == mavlink.MAV_RESULT_ACCEPTED and a.command == mavlink.MAV_CMD_INJECT_FAILURE
        assert (a.target_system, a.target_component) == (GCS_SYSTEM_ID, GCS_COMPONENT)
        assert plant.losses()[1] == 1.0
        # the change is broadcast and the parameter agrees
        assert ap.expect("PARAM_VALUE", where=lambda m: m.param_id == "SIM_MOT2_LOSS").param_value == 1.0
        refused = [
            (inject(mavlink.FAILURE_TYPE_OFF, 7), mavlink.MAV_RESULT_DENIED),
            (inject(mavlink.FAILURE_TYPE_OFF, float("nan")), mavlink.MAV_RESULT_DENIED),
            (inject(mavlink.FAILURE_TYPE_OFF, 1, unit=55), mavlink.MAV_RESULT_DENIED),
            (inject(float("nan"), 1), mavlink.MAV_RESULT_DENIED),
            (inject(mavlink.FAILURE_TYPE_OFF, 1, unit=mavlink.FAILURE_UNIT_SENSOR_GYRO), mavlink.MAV_RESULT_UNSUPPORTED),
            (inject(mavlink.FAILURE_TYPE_STUCK, 1), mavlink.MAV_RESULT_UNSUPPORTED),
            (inject(mavlink.FAILURE_TYPE_OFF, 7, as_int=True), mavlink.MAV_RESULT_DENIED),
        ]
        for msg, result in refused:
            ap.send_as_gcs(msg)
            assert ack().result == result
            text = ap.expect("STATUSTEXT")
            assert text.severity == mavlink.MAV_SEVERITY_WARNING and "inject failure" in text.text
        assert plant.losses() == (0.0, 1.0, 0.0, 0.0, 0.0, 0.0)
        # an unknown command addressed to the sim
        ap.send_as_gcs(mavlink.MAVLink_command_long_message(SYSTEM_ID, SIM_COMPONENT,
                                                            mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0))
        assert ack().result == mavlink.MAV_RESULT_UNSUPPORTED
        # parameters: refused writes answer the unchanged value
        for bad in (2.0, -0.5, float("nan")):
            ap.send_as_gcs(param_set("SIM_MOT1_LOSS", bad))
            pv = ap.expect("PARAM_VALUE", where=lambda m: m.param_id == "SIM_MOT1_LOSS")
            assert pv.param_value == 0.0
        assert plant.losses()[0] == 0.0
        ap.send_as_gcs(param_set("SIM_MOT1_LOSS", 0.95))
        assert ap.expect("PARAM_VALUE", where=lambda m: m.param_id == "SIM_MOT1_LOSS").param_value == \
            pytest.approx(0.95)
        assert plant.losses()[0] == pytest.approx(0.95)
        # COMMAND_INT, FAILURE_TYPE_OK for all motors clears everything
        ap.send_as_gcs(inject(mavlink.FAILURE_TYPE_OK, 0, as_int=True))
        assert ack().result == mavlink.MAV_RESULT_ACCEPTED
        assert plant.losses() == (0.0,) * 6
        ap.send_as_gcs(mavlink.MAVLink_param_request_list_message(SYSTEM_ID, SIM_COMPONENT))
        names = set()
        while len(names) < 31:
            names.add(ap.expect("PARAM_VALUE", where=lambda m: m.param_count == 31).param_id)
        assert {f"SIM_MOT{n}_{kind}" for n in range(1, 7) for kind in ("LOSS", "TLOSS", "AT_S")} | {
            "SIM_GPS_FAIL", "SIM_MAG_FAIL", "SIM_BARO_FAIL", "SIM_ACC_FAIL", "SIM_GYR_FAIL", "SIM_GPS_GLITCH",
            "SIM_GPS_DRIFT", "SIM_MAG_DIST", "SIM_BARO_OFS",
            "SIM_WIND_SPD", "SIM_WIND_DIR", "SIM_WIND_TURB", "SIM_DRAG_CDA"} == names
    finally:
        ap.stop()
        sim.stop()


@pytest.mark.timeout(60)
def test_stall_says_so_once_holds_time_and_resumes():
    sim = SimThread(duration_s=0.6, timeout_s=0.15)
    ap = FakeAutopilot(sim.link.local_address, pause=(200_000, 0.7))
    try:
        sim.thread.join(30.0)
    finally:
        ap.stop()
        sim.stop()
    lines = sim.out.getvalue().splitlines()
    waiting = [ln for ln in lines if "waiting for HIL_ACTUATOR_CONTROLS" in ln]
    assert waiting == [f"sim: waiting for HIL_ACTUATOR_CONTROLS for t=0.200 s from "
                       f"{ap.link.local_address[0]}:{ap.link.local_address[1]} (resending)"]
    assert sum("resumed" in ln for ln in lines) == 1
    times = ap.sensor_times
    resent = [t for t in times if t == 200_000]
    assert sim.summary.resends >= 3 and len(resent) == sim.summary.resends + 1
    # time never advanced during the pause, and the run went on to the end
    distinct = sorted(set(times))
    assert all(b - a == 4000 for a, b in zip(distinct, distinct[1:]))
    assert distinct[-1] == 596_000 and sim.summary.time_s == pytest.approx(0.6)


def capture(seed, noise=True):
    sim = SimThread(duration_s=0.4, seed=seed, noise=noise)
    ap = FakeAutopilot(sim.link.local_address)
    try:
        sim.thread.join(30.0)
    finally:
        ap.stop()
        sim.stop()
    assert len(ap.sensor_times) == 100
    return ap.datagrams


@pytest.mark.timeout(60)
def test_same_seed_same_bytes_different_seed_different_noise():
    a, b, c = capture(7), capture(7), capture(8)
    assert a == b
    assert a != c and len(a) == len(c)


@pytest.mark.timeout(60)
def test_garbage_and_stale_answers_are_counted_and_ignored():
    sim = SimThread(duration_s=0.2)
    junk = [b"\x00\x01garbage", b"\xfd\x05\x00\x00\x00\x01\x01", bytes(300)]
    ap_holder = {}
    ap_stored = threading.Event()     # the law runs on the fake's thread, which starts in __init__

    def law(state):
        # before the real answer: a stale one (wrong time) and three garbled datagrams
        assert ap_stored.wait(5.0), "the test never stored the fake autopilot"
        ap = ap_holder["ap"]
        if ap.answers == 10:
            stale = mavlink.MAVLink_hil_actuator_controls_message(123, [0.5] * 16, ARMED, LOCKSTEP)
            ap.link.send(stale)
            for j in junk:
                ap.link.send_bytes(j)
        return [0.0] * 16

    ap = FakeAutopilot(sim.link.local_address, law=law)
    ap_holder["ap"] = ap
    ap_stored.set()
    try:
        sim.thread.join(30.0)
    finally:
        ap.stop()
        sim.stop()
    assert sim.summary.stale_controls == 1 and sim.summary.bad_packets == 3
    assert sim.summary.time_s == pytest.approx(0.2) and len(ap.sensor_times) == 50


@pytest.mark.timeout(60)
def test_speedup_paces_to_the_requested_real_time_factor():
    sim = SimThread(duration_s=1.0)
    sim.server.speedup = 4.0
    ap = FakeAutopilot(sim.link.local_address)
    try:
        sim.thread.join(30.0)
    finally:
        ap.stop()
        sim.stop()
    # Pacing may never run faster than asked (sleep-debt pacing sleeps off any lead);
    # how close to 4x it gets depends on the machine's load, so only the ceiling is
    # asserted. That the lockstep did not stall is its count of resends, not a wall-time floor.
    assert sim.summary.real_time_factor < 4.1
    assert sim.summary.time_s == pytest.approx(1.0) and sim.summary.resends == 0
    assert "real-time factor" in sim.out.getvalue().splitlines()[-1]


@pytest.mark.timeout(30)
def test_a_ground_station_heartbeat_does_not_start_or_capture_the_link():
    sim = SimThread(duration_s=0.1)
    gcs = UdpLink(peer=sim.link.local_address, system_id=GCS_SYSTEM_ID, component_id=GCS_COMPONENT)
    try:
        gcs.send(mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3))
        assert gcs.recv(0.3) == [] and sim.sim.time_usec == 0
        ap = FakeAutopilot(sim.link.local_address)
        sim.thread.join(20.0)
        ap.stop()
        assert len(ap.sensor_times) == 25 and gcs.recv(0.05) == []
    finally:
        gcs.close()
        sim.stop()
