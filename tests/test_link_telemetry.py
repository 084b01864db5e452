"""Telemetry: stream scheduling in sim time, interval/request commands, message contents."""
import math
from collections import Counter

import pytest

from autopilot.link import telemetry
from autopilot.link.commands import CommandService
from autopilot.link.snapshot import VehicleSnapshot
from mqshared.statustext import StatusText
from autopilot.link.streams import DEFAULT_INTERVALS_US, StreamScheduler, TelemetryService
from autopilot.topics import FlightMode, LandedState, Reference
from mqshared.flight_modes import MODES
from mqshared.geo import GeoOrigin
from mqshared.mavlink_ids import mavlink
from mqshared.rotations import quat_from_euler
from test_link_wire import VEHICLE, types, wire, wire_all

ID = {name: getattr(mavlink, f"MAVLINK_MSG_ID_{name}") for name in (
    "HEARTBEAT", "SYS_STATUS", "ATTITUDE", "HOME_POSITION", "AUTOPILOT_VERSION", "AVAILABLE_MODES",
    "MESSAGE_INTERVAL", "MISSION_CURRENT", "CURRENT_MODE", "GLOBAL_POSITION_INT", "HIL_SENSOR",
    "SERVO_OUTPUT_RAW", "EXTENDED_SYS_STATE", "BATTERY_STATUS", "LOCAL_POSITION_NED")}
ORIGIN = GeoOrigin(35.7058, 4.5419, 470.0)
STEP_US = 4000                      # 250 Hz control step


def run(sched, seconds, step_us=STEP_US, start=0):
    counts = Counter()
    for t in range(start, start + int(seconds * 1e6), step_us):
        counts.update(sched.due(t))
    return counts


def test_default_rates_in_sim_time():
    counts = run(StreamScheduler(), 10.0)
    assert counts[ID["HEARTBEAT"]] == 10 and counts[ID["SYS_STATUS"]] == 10
    assert counts[ID["ATTITUDE"]] == 500 and counts[ID["SERVO_OUTPUT_RAW"]] == 500
    assert counts[ID["CURRENT_MODE"]] == 5
    assert ID["HIL_SENSOR"] not in counts


def test_grid_does_not_drift_with_an_odd_step():
    counts = run(StreamScheduler(), 30.0, step_us=3000)      # 20 ms interval, 3 ms calls
    assert counts[ID["ATTITUDE"]] == 1500                     # 50 Hz on average, no drift
    assert counts[ID["HEARTBEAT"]] == 30


def test_set_message_interval_semantics():
    s = StreamScheduler()
    assert s.set_interval(ID["ATTITUDE"], 100_000) == mavlink.MAV_RESULT_ACCEPTED
    assert s.set_interval(ID["HEARTBEAT"], -1) == mavlink.MAV_RESULT_ACCEPTED
    counts = run(s, 2.0)
    assert counts[ID["ATTITUDE"]] == 20 and counts[ID["HEARTBEAT"]] == 0
    assert s.interval_us(ID["HEARTBEAT"]) == -1 and s.interval_us(ID["ATTITUDE"]) == 100_000
    assert s.set_interval(ID["ATTITUDE"], 0) == mavlink.MAV_RESULT_ACCEPTED      # back to default
    assert s.interval_us(ID["ATTITUDE"]) == DEFAULT_INTERVALS_US[ID["ATTITUDE"]]
    assert run(s, 1.0, start=2_000_000)[ID["ATTITUDE"]] == 50
    for bad_id in (ID["HIL_SENSOR"], 9999):
        assert s.set_interval(bad_id, 1000) == mavlink.MAV_RESULT_UNSUPPORTED
    for bad_us in (-2, -0.5, math.nan):
        assert s.set_interval(ID["ATTITUDE"], bad_us) == mavlink.MAV_RESULT_DENIED
    assert s.interval_us(ID["ATTITUDE"]) == 20_000 and s.interval_us(9999) == 0


def test_one_shot_request_and_time_reset():
    s = StreamScheduler()
    s.set_interval(ID["HOME_POSITION"], -1)
    s.due(0)
    s.request(ID["HOME_POSITION"])
    s.request(ID["HOME_POSITION"])
    assert s.due(4000).count(ID["HOME_POSITION"]) == 1
    assert ID["HOME_POSITION"] not in s.due(8000)
    s.due(2_000_000)
    assert ID["HEARTBEAT"] in s.due(0)                         # sim restarted: streams restart


def snap(**kw):
    base = dict(time_usec=1_234_567_000, mode=FlightMode.MISSION, armed=True, landed_state=LandedState.IN_AIR,
                hil_connected=True, gps_fix=True, estimator_ok=True, prearm_ok=True,
                p_W_m=(100.0, -50.0, -3.0), v_W_m_s=(1.0, -2.0, 0.5), euler_rad=(0.1, -0.2, -0.5),
                omega_B_rad_s=(0.01, 0.02, 0.03), origin=ORIGIN, home_p_W_m=(0.0, 0.0, 0.0),
                motors_normalized=(0.0, 0.5, 1.0, 1.2, -0.1, 0.25), mission_seq=2, mission_total=5,
                mission_state=mavlink.MISSION_STATE_ACTIVE)
    base.update(kw)
    return VehicleSnapshot(**base)


def built(name, s):
    return wire(getattr(telemetry, name)(s), VEHICLE)


def test_heartbeat_and_sys_status():
    hb = built("heartbeat", snap())
    assert (hb.type, hb.autopilot, hb.system_status) == (
        mavlink.MAV_TYPE_HEXAROTOR, mavlink.MAV_AUTOPILOT_GENERIC, mavlink.MAV_STATE_ACTIVE)
    assert hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED and hb.custom_mode == (4 << 16) | (4 << 24)
    assert built("heartbeat", snap(armed=False)).system_status == mavlink.MAV_STATE_STANDBY
    ok, lost = built("sys_status", snap()), built("sys_status", snap(hil_connected=False))
    gyro, gps = mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO, mavlink.MAV_SYS_STATUS_SENSOR_GPS
    assert ok.onboard_control_sensors_present & gyro and ok.onboard_control_sensors_health & gyro
    assert lost.onboard_control_sensors_present == ok.onboard_control_sensors_present
    assert not lost.onboard_control_sensors_health & (gyro | gps | mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS)
    no_prearm = built("sys_status", snap(prearm_ok=False))
    assert not no_prearm.onboard_control_sensors_health & mavlink.MAV_SYS_STATUS_PREARM_CHECK
    assert (ok.voltage_battery, ok.current_battery, ok.battery_remaining) == (0xFFFF, -1, -1)


def test_position_messages():
    s = snap()
    lat, lon, alt = ORIGIN.to_geodetic(100.0, -50.0, -3.0)
    g = built("global_position_int", s)
    assert (g.lat, g.lon, g.alt, g.relative_alt) == (round(lat * 1e7), round(lon * 1e7), 473000, 3000)
    assert (g.vx, g.vy, g.vz, g.time_boot_ms) == (100, -200, 50, 1_234_567)
    assert g.hdg == round((360 - math.degrees(0.5)) * 100)
    assert built("global_position_int", snap(v_W_m_s=(400.0, 0.0, 0.0))).vx == 32767
    lp = built("local_position_ned", s)
    assert (lp.x, lp.y, lp.z, lp.vx) == pytest.approx((100.0, -50.0, -3.0, 1.0))
    a = built("attitude", s)
    assert (a.roll, a.pitch, a.yaw, a.yawspeed) == pytest.approx((0.1, -0.2, -0.5, 0.03))
    h = built("home_position", snap(home_p_W_m=(1.0, 2.0, -0.5)))
    hl = ORIGIN.to_geodetic(1.0, 2.0, -0.5)
    assert (h.latitude, h.longitude, h.altitude) == (round(hl[0] * 1e7), round(hl[1] * 1e7), 470500)
    # x, y, z: where the point sent (rounded to degE7, mm) lies in the local frame
    assert (h.x, h.y, h.z) == pytest.approx(ORIGIN.to_ned(h.latitude * 1e-7, h.longitude * 1e-7,
                                                          h.altitude * 1e-3), abs=1e-6)
    assert (h.x, h.y, h.z) == pytest.approx((1.0, 2.0, -0.5), abs=0.01)
    for name in ("global_position_int", "home_position"):
        assert getattr(telemetry, name)(snap(origin=None)) is None
    assert telemetry.home_position(snap(home_p_W_m=None)) is None


def test_state_and_output_messages():
    s = snap()
    assert built("extended_sys_state", s).landed_state == mavlink.MAV_LANDED_STATE_IN_AIR
    sv = built("servo_output_raw", s)
    assert [getattr(sv, f"servo{i}_raw") for i in range(1, 9)] == [1000, 1500, 2000, 2000, 1000, 1250, 0, 0]
    # clipped to [0, 1] as min(1, max(0, u)) clips (NaN -> 0), rounded half to even
    edge = (float("nan"), -0.0, float("inf"), float("-inf"), 1.0, 0.0005, 0.0015, 0.9994999, -3.0)
    for us in (edge[:6], edge[3:]):
        sv = telemetry.servo_output_raw(snap(motors_normalized=us))
        assert [getattr(sv, f"servo{i}_raw") for i in range(1, 7)] == \
            [1000 + round(1000 * min(1.0, max(0.0, u))) for u in us]
    b = built("battery_status", s)
    assert b.voltages[0] == 0xFFFF and b.battery_remaining == -1 and b.current_battery == -1
    mc = built("mission_current", s)
    assert (mc.seq, mc.total, mc.mission_state, mc.mission_mode) == (2, 5, mavlink.MISSION_STATE_ACTIVE, 1)
    assert built("mission_current", snap(mode=FlightMode.HOLD)).mission_mode == 2


def test_reference_messages():
    assert telemetry.position_target_local_ned(snap()) is None
    assert telemetry.attitude_target(snap()) is None
    ref = Reference(0, (4.0, 3.0, -3.0), (0.8, 0.0, 0.0), (0.0, 0.1, 0.0), 0.2, 0.05)
    p = built("position_target_local_ned", snap(reference=ref))
    assert (p.coordinate_frame, p.type_mask) == (mavlink.MAV_FRAME_LOCAL_NED, 0)
    assert (p.x, p.y, p.z, p.vx, p.afy, p.yaw, p.yaw_rate) == pytest.approx((4.0, 3.0, -3.0, 0.8, 0.1, 0.2, 0.05))
    at = built("attitude_target", snap(att_ref_euler_rad=(0.05, -0.1, 0.2), thrust_ref_norm=0.6))
    assert list(at.q) == pytest.approx(list(quat_from_euler(0.05, -0.1, 0.2)), abs=1e-7)
    assert at.thrust == pytest.approx(0.6)
    assert at.type_mask & mavlink.ATTITUDE_TARGET_TYPEMASK_BODY_ROLL_RATE_IGNORE
    assert not at.type_mask & mavlink.ATTITUDE_TARGET_TYPEMASK_THROTTLE_IGNORE


def test_autopilot_version_bits():
    v = wire(telemetry.autopilot_version((1, 2, 3), b"abc1234"), VEHICLE)
    for bit in ("MAVLINK2", "MISSION_INT", "COMMAND_INT", "PARAM_ENCODE_C_CAST"):
        assert v.capabilities & getattr(mavlink, f"MAV_PROTOCOL_CAPABILITY_{bit}"), bit
    for bit in ("MISSION_FENCE", "MISSION_RALLY", "PARAM_ENCODE_BYTEWISE", "FTP", "MISSION_FLOAT"):
        assert not v.capabilities & getattr(mavlink, f"MAV_PROTOCOL_CAPABILITY_{bit}"), bit
    assert v.flight_sw_version == (1 << 24) | (2 << 16) | (3 << 8) | mavlink.FIRMWARE_VERSION_TYPE_DEV
    assert bytes(v.flight_custom_version) == b"abc1234\x00"


@pytest.fixture
def link():
    tel, cmds = TelemetryService(), CommandService(1, 1)
    cmds.register(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, tel.handle_set_message_interval)
    cmds.register(mavlink.MAV_CMD_REQUEST_MESSAGE, tel.handle_request_message)
    cmds.register(mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, tel.handle_request_capabilities)
    return tel, cmds


def command(cmds, command_id, *params):
    p = list(params) + [0.0] * (7 - len(params))
    return wire_all(cmds.handle(wire(mavlink.MAVLink_command_long_message(1, 1, command_id, 0, *p))))


def test_streams_of_one_rate_are_spread_over_the_control_steps():
    sched = StreamScheduler()
    # the reference keeps phase 0 on the absolute 20 ms grid, with the forwarded ground truth,
    # wherever the first tick falls
    late = StreamScheduler()
    late.due(6000)
    target = [t for t in range(6000, 100_000, 2000)
              if mavlink.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED in late.due(t)]
    assert target[:3] == [20_000, 40_000, 60_000]
    sent = [sched.due(t) for t in range(0, 1_000_000, 4000)]
    per_step = [len(ids) for ids in sent]
    counts = Counter(m for ids in sent for m in ids)
    fast = [m for m, i in DEFAULT_INTERVALS_US.items() if i == 20_000]
    # every default stream once per interval (its first send staggered), but spread out
    for msg_id, interval in DEFAULT_INTERVALS_US.items():
        assert 1_000_000 // interval <= counts[msg_id] <= 1_000_000 // interval + 1
    assert max(per_step[5:]) <= 2 + sum(1 for i in DEFAULT_INTERVALS_US.values() if i > 20_000)
    assert len(fast) >= 5 and max(per_step[5:]) < len(fast)


def test_tick_sends_due_messages_and_changes(link):
    tel, _ = link
    first = wire_all(tel.tick(snap(time_usec=0, origin=None)))
    assert "HEARTBEAT" in types(first) and "GLOBAL_POSITION_INT" not in types(first)
    # the next streams start staggered, one control period (4 ms) apart
    assert types(wire_all(tel.tick(snap(time_usec=4000, origin=None)))) == ["SYS_STATUS", "ATTITUDE"]
    changed = wire_all(tel.tick(snap(time_usec=8000, mission_seq=3, mode=FlightMode.HOLD)))
    assert types(changed)[-2:] == ["MISSION_CURRENT", "CURRENT_MODE"] and changed[-2].seq == 3
    assert "MISSION_CURRENT" not in types(wire_all(tel.tick(snap(time_usec=12000, mission_seq=3,
                                                                   mode=FlightMode.HOLD))))


def test_request_message_command(link):
    tel, cmds = link
    out = command(cmds, mavlink.MAV_CMD_REQUEST_MESSAGE, ID["AUTOPILOT_VERSION"])
    assert types(out) == ["COMMAND_ACK", "AUTOPILOT_VERSION"] and out[0].result == mavlink.MAV_RESULT_ACCEPTED
    tel.tick(snap(time_usec=0, origin=None))
    out = command(cmds, mavlink.MAV_CMD_REQUEST_MESSAGE, ID["HOME_POSITION"])
    assert out[0].result == mavlink.MAV_RESULT_TEMPORARILY_REJECTED and "not available yet" in out[1].text
    again = command(cmds, mavlink.MAV_CMD_REQUEST_MESSAGE, ID["HOME_POSITION"])    # MAVSDK polls at 2 Hz
    assert types(again) == ["COMMAND_ACK"] and again[0].result == mavlink.MAV_RESULT_TEMPORARILY_REJECTED
    tel.tick(snap(time_usec=4000))
    out = command(cmds, mavlink.MAV_CMD_REQUEST_MESSAGE, ID["HOME_POSITION"])
    assert types(out) == ["COMMAND_ACK"] and out[0].result == mavlink.MAV_RESULT_ACCEPTED
    # one-shot (HOME_POSITION's stream starts only at 16 ms; EXTENDED_SYS_STATE's at 8 ms)
    assert types(wire_all(tel.tick(snap(time_usec=8000)))) == ["EXTENDED_SYS_STATE", "LOCAL_POSITION_NED",
                                                              "HOME_POSITION"]
    out = command(cmds, mavlink.MAV_CMD_REQUEST_MESSAGE, ID["AVAILABLE_MODES"], 0)
    assert types(out) == ["COMMAND_ACK"] + ["AVAILABLE_MODES"] * len(MODES)      # the mode table's rows
    out = command(cmds, mavlink.MAV_CMD_REQUEST_MESSAGE, ID["AVAILABLE_MODES"], 9)
    assert out[0].result == mavlink.MAV_RESULT_DENIED
    out = command(cmds, mavlink.MAV_CMD_REQUEST_MESSAGE, ID["MESSAGE_INTERVAL"], ID["ATTITUDE"])
    assert types(out) == ["COMMAND_ACK", "MESSAGE_INTERVAL"]
    assert (out[1].message_id, out[1].interval_us) == (ID["ATTITUDE"], 20000)
    out = command(cmds, mavlink.MAV_CMD_REQUEST_MESSAGE, 397)        # QGC: COMPONENT_METADATA
    assert out[0].result == mavlink.MAV_RESULT_UNSUPPORTED and out[1].severity == mavlink.MAV_SEVERITY_INFO
    out = command(cmds, mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, 1)
    assert types(out) == ["COMMAND_ACK", "AUTOPILOT_VERSION"]


def test_set_message_interval_command(link):
    tel, cmds = link
    # MAVSDK right after discovery: EXTENDED_SYS_STATE at 1 s
    out = command(cmds, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, ID["EXTENDED_SYS_STATE"], 1_000_000)
    assert types(out) == ["COMMAND_ACK"] and out[0].result == mavlink.MAV_RESULT_ACCEPTED
    command(cmds, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, ID["GLOBAL_POSITION_INT"], 200_000)
    assert tel.scheduler.interval_us(ID["GLOBAL_POSITION_INT"]) == 200_000
    out = command(cmds, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, ID["HIL_SENSOR"], 1000)
    assert out[0].result == mavlink.MAV_RESULT_UNSUPPORTED and "not streamed" in out[1].text


def test_statustext_chunking():
    st = StatusText()
    assert len(st.build("x" * 50)) == 1 and st.build("x" * 50)[0].id == 0
    chunks = wire_all(st.build("y" * 100, mavlink.MAV_SEVERITY_CRITICAL))
    assert [c.text for c in chunks] == ["y" * 50, "y" * 50, ""]       # NUL chunk ends the sequence
    assert {c.severity for c in chunks} == {mavlink.MAV_SEVERITY_CRITICAL}
    assert [c.chunk_seq for c in chunks] == [0, 1, 2] and len({c.id for c in chunks}) == 1
    assert st.build("z" * 51)[0].id != chunks[0].id
    assert wire(st.build("café")[0], VEHICLE).text == "caf?"
