"""The vehicle in-process, no sockets: fed datagrams built by the sim's own classes.

A HilBench closes the loop with the harness's in-process lockstep
(mqharness/lockstep.py: the sim's period datagram, Vehicle.on_hil_datagram, the
answer decoded and applied, as the two programs do over UDP). Wall time is a
number the bench advances (4 ms per period, as at speedup 1).
"""
import pytest

from autopilot.settings import load_settings
from autopilot.vehicle import Vehicle
from mqharness.lockstep import LockstepPair
from mqshared.airframe import load_airframe
from mqshared.mavlink_ids import GCS_COMPONENT, GCS_SYSTEM_ID, SYSTEM_ID, mavlink
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import load_sim_config
from sim.link.codec import split_actuator_controls

LOCKSTEP = mavlink.HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP
ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
GYRO = mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO
PERIOD_WALL_S = 0.004


def new_sim(seed=1):
    return build_simulation(load_sim_config(DEFAULT_CONFIG), load_airframe(DEFAULT_AIRFRAME),
                            seed=seed, noise=False)


class HilBench:
    def __init__(self, estimator="truth"):
        self.pair = LockstepPair(new_sim(), Vehicle(load_settings("at2fbc", estimator)))
        self.gcs = mavlink.MAVLink(None, GCS_SYSTEM_ID, GCS_COMPONENT)
        self.parser = mavlink.MAVLink(None, 0, 0)
        self.wall = 0.0
        self.to_gcs, self.to_hil, self.log = [], [], []

    # A new sim (a restarted sim process) or vehicle gets a new pair: its frames are numbered afresh.
    @property
    def sim(self):
        return self.pair.sim

    @sim.setter
    def sim(self, sim):
        self.pair = LockstepPair(sim, self.pair.vehicle)

    @property
    def vehicle(self):
        return self.pair.vehicle

    @vehicle.setter
    def vehicle(self, vehicle):
        self.pair = LockstepPair(self.pair.sim, vehicle)

    def datagram(self):
        """(time_usec, bytes) of the next period's sensor datagram, not yet fed to the vehicle."""
        return self.pair.period.period_datagram()

    def _take(self, box):
        for data in box.gcs:
            self.to_gcs += self.parser.parse_buffer(data) or []
        self.to_hil += box.hil
        self.log += box.log

    def feed(self, data):
        """One datagram to the vehicle: the decoded answer (time_usec, flags, controls, mode) and its bytes."""
        answers = []
        self._take(self.vehicle.on_hil_datagram(data, self.wall, answers.append))
        assert len(answers) == 1, "every HIL_SENSOR gets exactly one answer"
        found, rest = split_actuator_controls(answers[0])
        assert len(found) == 1 and rest == b""
        return found[0], answers[0]

    def step(self, n=1):
        """n lockstep periods; returns the last (sensor time_usec, answer)."""
        for _ in range(n):
            self._take(self.pair.step(self.wall))
            found, _ = split_actuator_controls(self.pair.last_answer)
            self.wall += PERIOD_WALL_S
            self._take(self.vehicle.on_wall_tick(self.wall))
        return found[0][0], found[0]

    def command(self, command, *params):
        p = list(params) + [0.0] * (7 - len(params))
        msg = mavlink.MAVLink_command_long_message(SYSTEM_ID, 1, command, 0, *p)
        before = len(self.to_gcs)
        self._take(self.vehicle.on_gcs_datagram(msg.pack(self.gcs), self.wall))
        acks = [m for m in self.to_gcs[before:] if m.get_type() == "COMMAND_ACK" and m.command == command]
        assert len(acks) == 1
        return acks[0].result

    def sent(self, kind):
        return [m for m in self.to_gcs if m.get_type() == kind]

    def texts(self):
        """STATUSTEXT lines, multi-chunk ones (id != 0) joined."""
        lines, open_ids = [], {}
        for m in self.sent("STATUSTEXT"):
            if m.id == 0:
                lines.append(m.text)
            elif m.id in open_ids:
                lines[open_ids[m.id]] += m.text
            else:
                open_ids[m.id] = len(lines)
                lines.append(m.text)
        return lines


def test_disarmed_answers_carry_sensor_time_lockstep_and_zero_controls():
    bench = HilBench()
    for _ in range(300):
        t_usec, (time_usec, flags, controls, mode) = bench.step()
        assert time_usec == t_usec
        assert flags & LOCKSTEP
        assert not mode & ARMED
        assert tuple(controls) == (0.0,) * 16
    assert bench.sim.time_usec == 300 * 4000           # lockstep: one period per answer


def test_armed_on_ground_idles_then_takes_off():
    bench = HilBench()
    bench.step(50)
    assert bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mavlink.MAV_RESULT_ACCEPTED
    _, (_, _, controls, mode) = bench.step(5)
    assert mode & ARMED
    assert controls[:6] == pytest.approx([0.1] * 6) and tuple(controls[6:]) == (0.0,) * 10
    assert bench.command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 2.0) == mavlink.MAV_RESULT_ACCEPTED
    bench.step(750)                                    # 3 s of sim time
    altitude_m = -bench.sim.plant.truth().p_W_m[2]
    assert 1.2 < altitude_m < 2.6
    beats = bench.sent("HEARTBEAT")
    assert beats[-1].base_mode & ARMED
    assert any("Takeoff complete" in t for t in bench.texts())


def test_resent_sensor_is_answered_without_a_second_control_step():
    bench = HilBench()
    bench.step(50)
    bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    bench.command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 2.0)
    t_usec, data = bench.datagram()
    first, first_bytes = bench.feed(data)
    calls = []
    controller = bench.vehicle.controller
    original = controller.update
    controller.update = lambda *a: calls.append(a) or original(*a)
    again, again_bytes = bench.feed(data)              # the sim timed out and resent
    assert again_bytes == first_bytes and again[0] == t_usec
    assert calls == []
    bench.sim.advance(bench.sim.command_from_controls(first[2][:6], True))
    bench.step(1)                                      # the next period does step the controller
    assert len(calls) == 1


def lose_hil(bench, wall_gap_s=1.2):
    bench.wall += wall_gap_s
    before = len(bench.to_gcs)
    bench._take(bench.vehicle.on_wall_tick(bench.wall))
    return bench.to_gcs[before:]


def test_hil_loss_in_flight_is_reported_unhealthy_and_comes_back_disarmed():
    bench = HilBench()
    bench.step(50)
    bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    bench.command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 2.0)
    bench.step(500)
    assert bench.sent("HEARTBEAT")[-1].base_mode & ARMED
    out = lose_hil(bench)
    texts = [m for m in out if m.get_type() == "STATUSTEXT"]
    assert any("HIL link lost" in m.text and m.severity == mavlink.MAV_SEVERITY_CRITICAL for m in texts)
    status = [m for m in out if m.get_type() == "SYS_STATUS"]
    assert status and not status[-1].onboard_control_sensors_health & GYRO
    assert any("HIL link lost" in line for line in bench.log)
    # Sim time stands still: the ground keeps hearing a (disarmed) vehicle on wall time.
    later = lose_hil(bench, 1.6)
    beats = [m for m in later if m.get_type() == "HEARTBEAT"]
    assert beats and not beats[-1].base_mode & ARMED
    assert [m for m in later if m.get_type() == "SYS_STATUS"][-1].onboard_control_sensors_health & GYRO == 0
    # The sim answers again (same plant, later time): disarmed, zero rotors, and said so.
    _, (_, _, controls, mode) = bench.step(20)
    assert not mode & ARMED and tuple(controls) == (0.0,) * 16
    assert any("vehicle is disarmed, flight was lost" in t for t in bench.texts())
    # The plant is still up there (falling): no re-arming in the air.
    assert bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mavlink.MAV_RESULT_DENIED
    assert "arming in the air needs force" in bench.texts()[-1]


def test_hil_loss_on_the_ground_warns_once():
    bench = HilBench()
    bench.step(50)
    out = lose_hil(bench)
    warn = [m for m in out if m.get_type() == "STATUSTEXT" and "HIL link lost" in m.text]
    assert warn and warn[0].severity == mavlink.MAV_SEVERITY_WARNING
    assert [m for m in lose_hil(bench, 0.5) if m.get_type() == "STATUSTEXT"] == []
    assert bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mavlink.MAV_RESULT_DENIED


def test_before_the_sim_starts_heartbeats_go_out_on_wall_time():
    bench = HilBench()
    for wall in (0.0, 0.5, 1.0, 1.6, 3.2):
        bench.wall = wall
        bench._take(bench.vehicle.on_wall_tick(wall))
    beats = bench.sent("HEARTBEAT")
    assert len(beats) == 3                             # 0, 1.6, 3.2: never 3 s of silence
    assert {b.autopilot for b in beats} == {mavlink.MAV_AUTOPILOT_GENERIC}
    assert len(bench.sent("SYS_STATUS")) == 3
    # to the sim every 50 ms while it does not stream (a starting sim waits for one)
    assert len(bench.to_hil) == 5
    assert bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mavlink.MAV_RESULT_DENIED


def test_sim_restart_resets_the_estimator_and_ends_the_flight():
    bench = HilBench()
    bench.step(50)
    bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    bench.command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 2.0)
    bench.step(300)
    bench.sim = new_sim(seed=2)                        # a new sim process: time starts at 0 again
    t_usec, (time_usec, _, controls, mode) = bench.step(1)
    assert time_usec == t_usec == 0 and not mode & ARMED and tuple(controls) == (0.0,) * 16
    assert any("the sim restarted" in line for line in bench.log)
    n = len(bench.to_gcs)
    bench.step(100)                                    # 0.4 s: telemetry follows the new clock at once
    assert [m.time_boot_ms for m in bench.to_gcs[n:] if m.get_type() == "ATTITUDE"][-1] < 400
    bench.step(300)                                    # the new plant rests on the ground: landed after 1 s
    assert any("flight was lost" in t for t in bench.texts())
    assert "Sim restarted: estimator reset" in bench.texts()
    assert bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mavlink.MAV_RESULT_ACCEPTED


def test_gps_raw_int_reports_the_last_hil_gps():
    bench = HilBench(estimator="ekf")
    bench.step(1000)
    raw = bench.sent("GPS_RAW_INT")
    assert len(raw) >= 10                               # 5 Hz of sim time once the estimator runs
    home = load_sim_config(DEFAULT_CONFIG).home
    assert raw[-1].fix_type == mavlink.GPS_FIX_TYPE_3D_FIX and raw[-1].satellites_visible > 0
    assert abs(raw[-1].lat - round(home.lat_deg * 1e7)) < 10 and abs(raw[-1].lon - round(home.lon_deg * 1e7)) < 10


def test_gcs_frames_are_numbered_and_cross_parameter_rules_refuse_writes():
    v = Vehicle(load_settings("at2fbc", "truth"))
    gcs = mavlink.MAVLink(None, GCS_SYSTEM_ID, GCS_COMPONENT)
    parser = mavlink.MAVLink(None, 0, 0)
    before = v.params.get("AT_C3_PHI")
    # c3 |c1| below c2 breaks the Hurwitz condition of the phi surface: in range, yet refused.
    bad = mavlink.MAVLink_param_set_message(SYSTEM_ID, 1, b"AT_C3_PHI", 0.5, mavlink.MAV_PARAM_TYPE_REAL32)
    box = v.on_gcs_datagram(bad.pack(gcs), 0.0)
    replies = [m for data in box.gcs for m in parser.parse_buffer(data)]
    value = [m for m in replies if m.get_type() == "PARAM_VALUE"][0]
    assert value.param_value == pytest.approx(before) and v.params.get("AT_C3_PHI") == before
    assert any(m.get_type() == "STATUSTEXT" and "refused" in m.text for m in replies)
    assert v.controller.gains.c3_phi == before
    # every frame the vehicle sends to the ground carries the next sequence number
    seqs = [m.get_seq() for m in replies]
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))
    ok = mavlink.MAVLink_param_set_message(SYSTEM_ID, 1, b"AT_C3_PHI", 4.0, mavlink.MAV_PARAM_TYPE_REAL32)
    v.on_gcs_datagram(ok.pack(gcs), 0.0)
    assert v.controller.gains.c3_phi == 4.0


@pytest.mark.parametrize("rate_hz, expected_dt_ms", [(100.0, {8.0, 12.0}), (250.0, {4.0}), (1000.0, {4.0})])
def test_control_rate_holds_on_a_sim_time_grid_with_the_true_dt(rate_hz, expected_dt_ms):
    v = Vehicle(load_settings("at2fbc", "truth", rate_hz=rate_hz))
    calls = []
    real = v.controller.update

    def spy(t_s, dt_s, est, ref):
        calls.append((t_s, dt_s))
        return real(t_s, dt_s, est, ref)

    v.controller.update = spy
    bench = HilBench()
    bench.vehicle = v
    bench.step(50)
    bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    bench.command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 2.0)
    bench.step(500)                                          # 2 s of sim time
    assert len(calls) > 50
    dts = {round(dt * 1e3, 6) for _, dt in calls[1:]}
    assert dts == expected_dt_ms
    span = calls[-1][0] - calls[0][0]
    assert (len(calls) - 1) / span == pytest.approx(min(rate_hz, 250.0), rel=0.05)


def test_events_go_out_once_when_sensors_outpace_the_control_rate():
    """At 100 Hz control on 250 Hz sensors, most samples make no new step: a step's event
    (here "Takeoff complete") is sent on the sample that made it, not on every later one."""
    bench = HilBench()
    bench.vehicle = Vehicle(load_settings("at2fbc", "truth", rate_hz=100.0))
    bench.step(50)
    bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    bench.command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 2.0)
    bench.step(1000)                                         # 4 s of sim time
    assert sum("Takeoff complete" in t for t in bench.texts()) == 1


def test_frames_to_the_ground_are_pymavlinks_bytes():
    """The vehicle frames with mqshared/hil_codec.py, not msg.pack(): every frame it sends the
    ground while flying (telemetry, NAMED_VALUE_FLOAT U1..U4, texts, ACKs) is the bytes
    pymavlink packs for the message it decodes to, with the same ids and sequence number."""
    bench = HilBench()
    frames = []
    take = bench._take

    def keep(box):
        frames.extend(box.gcs)
        take(box)

    bench._take = keep
    bench.step(50)
    assert bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mavlink.MAV_RESULT_ACCEPTED
    assert bench.command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 2.0) == mavlink.MAV_RESULT_ACCEPTED
    bench.step(300)
    parser = mavlink.MAVLink(None, 0, 0)
    kinds = set()
    for data in frames:
        (msg,) = parser.parse_buffer(data)
        mav = mavlink.MAVLink(None, msg.get_srcSystem(), msg.get_srcComponent())
        mav.seq = msg.get_seq()
        assert msg.pack(mav) == data, msg.get_type()
        kinds.add(msg.get_type())
    assert {"NAMED_VALUE_FLOAT", "ATTITUDE", "GLOBAL_POSITION_INT", "SERVO_OUTPUT_RAW", "ATTITUDE_TARGET",
            "HEARTBEAT", "STATUSTEXT", "COMMAND_ACK"} <= kinds
    # U1..U4 every 20 ms of sim time: the controller's wrench, U1 about the weight in the climb
    u = [m for m in bench.sent("NAMED_VALUE_FLOAT") if m.name in ("U1", "U2", "U3", "U4")]   # not MOTn_EFF
    assert [m.name for m in u[:4]] == ["U1", "U2", "U3", "U4"] and len(u) % 4 == 0
    assert {m.time_boot_ms for m in u[4:8]} == {u[0].time_boot_ms + 20}
    weight_n = bench.vehicle.airframe.mass_kg * bench.vehicle.airframe.gravity_m_s2
    assert all(0.5 * weight_n < m.value < 2.5 * weight_n for m in u[::4])
