"""IAE on a synthetic tlog written with pymavlink, whose answer is known analytically."""
import math

import numpy as np
import pytest

from ground import modes
from ground.flightlog import REPORT_MESSAGES, extract
from ground.report import compute_iae, markdown_table
from mqshared.metrics import integrate_abs
from ground.tlog import TlogReader, TlogWriter, read_tlog
from mqshared.geo import GeoOrigin
from mqshared.hil_codec import FrameHeader
from mqshared.mavlink_ids import SIM_COMPONENT, mavlink
from mqshared.rotations import quat_from_euler, wrap_pi

LAT0_E7, LON0_E7, ALT0_MM = 357058000, 45419000, 470000
HOME = GeoOrigin(LAT0_E7 * 1e-7, LON0_E7 * 1e-7, ALT0_MM * 1e-3)
T_END = 20.0


def ref_yaw(t):
    return wrap_pi(3.0 + 0.02 * t)            # crosses +pi at t = 7.08 s


def truth_ned(i):
    """Truth at sample i (50 Hz): one degE7 north and two east per sample, 3 m up: exact on the wire."""
    return HOME.to_ned((LAT0_E7 + i) * 1e-7, (LON0_E7 + 2 * i) * 1e-7, (ALT0_MM + 3000) * 1e-3)


def heartbeat(mission, armed):
    base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (mavlink.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0)
    sub = modes.SUB_MISSION if mission else modes.SUB_LOITER
    return mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_HEXAROTOR, mavlink.MAV_AUTOPILOT_GENERIC,
                                             base, modes.encode(modes.MAIN_AUTO, sub), 4, 3)


def write_synthetic(path):
    """Errors: x +0.1 m, y 0.05 (t - 10) m, z -0.02 m, phi 0.01, theta -0.02, psi +0.1 rad (wrapped)."""
    ap = mavlink.MAVLink(None, 1, 1)
    sim = mavlink.MAVLink(None, 1, SIM_COMPONENT)
    w = TlogWriter(path)
    w.write(mavlink.MAVLink_home_position_message(LAT0_E7, LON0_E7, ALT0_MM, 0, 0, 0, [1, 0, 0, 0],
                                                  0, 0, 0).pack(ap))
    hb_times = {25: (False, False), 75: (False, False), 125: (True, True), 175: (True, True)}
    for i in range(int(T_END * 50) + 1):
        t = i / 50
        if i % 2 == 0:                        # the reference at 25 Hz, linear between its samples
            n, e, d = truth_ned(i)
            msg = mavlink.MAVLink_position_target_local_ned_message(
                round(t * 1000), mavlink.MAV_FRAME_LOCAL_NED, 0, n - 0.1, e - 0.05 * (t - 10), d + 0.02,
                0, 0, 0, 0, 0, 0, ref_yaw(t), 0)
            w.write(msg.pack(ap))
        if i == 100:                          # the mission-start ack at t = 2 s, heartbeat later
            w.write(mavlink.MAVLink_command_ack_message(mavlink.MAV_CMD_DO_SET_MODE,
                                                        mavlink.MAV_RESULT_ACCEPTED, 0, 0, 255, 190).pack(ap))
        if i in hb_times:
            w.write(heartbeat(*hb_times[i]).pack(ap))
        q = quat_from_euler(0.01, -0.02, wrap_pi(ref_yaw(t) + 0.1))
        # Sample 0 is the vehicle on the ground at home: the report places the truth
        # around the true start point, so this pins the frame to HOME exactly.
        w.write(mavlink.MAVLink_hil_state_quaternion_message(
            round(t * 1e6), q, 0, 0, 0, LAT0_E7 + i, LON0_E7 + 2 * i, ALT0_MM + (3000 if i else 0),
            0, 0, 0, 0, 0, 0, 0, 0).pack(sim))
    w.write(b"\x00\x01garbage")                # a torn record at the end must not break reading
    w.close()


@pytest.fixture(scope="module")
def tlog(tmp_path_factory):
    path = tmp_path_factory.mktemp("iae") / "synthetic.tlog"
    write_synthetic(path)
    return path


def test_iae_matches_the_analytic_answer(tlog):
    r = compute_iae(tlog)
    assert r["t0_s"] == pytest.approx(2.0) and r["duration_s"] == pytest.approx(18.0)
    d = 18.0
    expected = {"x": 0.1 * d, "y": 0.05 * (8 ** 2 + 10 ** 2) / 2, "z": 0.02 * d,
                "phi": 0.01 * d, "theta": 0.02 * d, "psi": 0.1 * d}
    for axis, value in expected.items():
        assert r["iae"][axis] == pytest.approx(value, abs=2e-4), axis
    assert r["max_abs_error"]["y"] == pytest.approx(0.5, abs=1e-5)
    assert r["max_abs_error"]["psi"] == pytest.approx(0.1, abs=1e-5)
    assert r["samples"] == 901
    # the horizontal distance: x 0.1 m and y 0.5 m together at the window's end
    assert r["max_horizontal_error_m"] == pytest.approx(math.hypot(0.1, 0.5), abs=1e-5)


def test_iae_window_arguments(tlog):
    r = compute_iae(tlog, t0_s=5.0, duration_s=10.0)
    assert r["iae"]["x"] == pytest.approx(1.0, abs=1e-4)
    assert r["iae"]["y"] == pytest.approx(1.25, abs=1e-4)      # |0.05 (t - 10)| over 5..15 s
    assert r["max_horizontal_error_m"] == pytest.approx(math.hypot(0.1, 0.25), abs=1e-5)
    clipped = compute_iae(tlog, t0_s=15.0, duration_s=100.0)
    assert clipped["duration_s"] == pytest.approx(5.0)
    with pytest.raises(ValueError, match="holds no data"):
        compute_iae(tlog, t0_s=30.0)


def test_log_extraction(tlog):
    reader = TlogReader(tlog)
    msgs = [m for _, m in reader]
    assert reader.bad_frames > 0
    log = extract(msgs)
    assert len(log.truth_t_s) == 1001 and len(log.ref_t_s) == 501
    assert log.mission_start_s == pytest.approx(2.0)
    assert [m[1] for m in log.modes] == ["HOLD", "HOLD", "MISSION", "MISSION"]
    assert log.truth_p_W_m[-1] == pytest.approx(truth_ned(1000), abs=1e-9)
    assert log.truth_p_W_m[-1][2] == pytest.approx(-3.0)


def test_a_report_only_read_builds_what_the_report_needs_and_keeps_its_numbers(tmp_path, tlog):
    full = extract(read_tlog(tlog))
    msgs = read_tlog(tlog, REPORT_MESSAGES)
    built = {m.get_type() for m in msgs if type(m) is not FrameHeader}
    assert built == {"HOME_POSITION", "POSITION_TARGET_LOCAL_NED", "COMMAND_ACK", "HEARTBEAT",
                     "HIL_STATE_QUATERNION"}
    part = extract(msgs)
    for name in ("truth_t_s", "truth_p_W_m", "truth_euler_rad", "ref_t_s", "ref_p_W_m", "ref_yaw_rad"):
        assert np.array_equal(getattr(part, name), getattr(full, name)), name
    assert part.mission_start_s == full.mission_start_s and part.notes == full.notes
    # frames it did not build still count for the recording's gaps, and are still CRC-checked
    ap = mavlink.MAVLink(None, 1, 1)
    w = TlogWriter(tmp_path / "gap.tlog")
    for i in range(6):
        data = bytearray(mavlink.MAVLink_attitude_message(i, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0).pack(ap))
        ap.seq = (ap.seq + 1) % 256
        if i == 5:
            data[-3] ^= 0x55                         # corrupt: skipped, as a full read skips it
        if i != 2:
            w.write(bytes(data))
    w.close()
    reader = TlogReader(tmp_path / "gap.tlog", REPORT_MESSAGES)
    headers = [m for _, m in reader]
    assert [h.seq for h in headers] == [0, 1, 3, 4] and reader.bad_frames > 0
    assert extract(headers).lost_frames == 1 == extract(read_tlog(tmp_path / "gap.tlog")).lost_frames


def test_integrate_abs_is_exact_for_linear_errors():
    t = np.array([0.0, 1.0, 3.0])
    e = np.array([-1.0, 1.0, 1.0])                             # crosses zero at t = 0.5
    area, peak = integrate_abs(t, e, 0.0, 3.0)
    assert area == pytest.approx(0.25 + 0.25 + 2.0) and peak == 1.0
    area, _ = integrate_abs(t, e, 0.25, 2.0)                   # ends interpolated
    assert area == pytest.approx(0.5 * 0.25 * 0.5 + 0.25 + 1.0)


def test_missing_pieces_are_named(tmp_path):
    path = tmp_path / "hb.tlog"
    with TlogWriter(path) as w:
        w.write(heartbeat(True, True).pack(mavlink.MAVLink(None, 1, 1)))
    with pytest.raises(ValueError, match="no ground truth"):
        compute_iae(path)
    with pytest.raises(ValueError, match="file not found"):
        read_tlog(tmp_path / "none.tlog")
    empty = tmp_path / "empty.tlog"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="no MAVLink messages"):
        read_tlog(empty)


def test_pymavlink_reads_our_tlog(tlog):
    import os
    os.environ["MAVLINK20"] = "1"
    from pymavlink import mavutil
    log = mavutil.mavlink_connection(str(tlog), dialect="development")
    n = 0
    while log.recv_match(type="HIL_STATE_QUATERNION") is not None:
        n += 1
    assert n == 1001


def test_markdown_table(tlog):
    table = markdown_table(compute_iae(tlog))
    rows = [line for line in table.splitlines() if line.startswith("| ")]
    assert rows[0].startswith("| axis") and len(rows) == 7
    assert rows[1] == "| x | 1.8000 | m s | 0.1000 | m |"
    assert math.isclose(float(rows[2].split("|")[2]), 4.1, abs_tol=1e-3)


def test_datagrams_of_several_frames_become_one_record_each(tmp_path):
    mav = mavlink.MAVLink(None, 1, 1)
    frames = [mavlink.MAVLink_named_value_float_message(i, b"U1", float(i)).pack(mav) for i in range(3)]
    w = TlogWriter(tmp_path / "d.tlog")
    w.write_datagram(b"".join(frames) + frames[0][:5])      # a torn tail is dropped
    w.close()
    msgs = read_tlog(tmp_path / "d.tlog")
    assert [m.value for m in msgs] == [0.0, 1.0, 2.0] and w.count == 3


def test_frames_missing_from_the_recording_are_counted(tmp_path):
    ap = mavlink.MAVLink(None, 1, 1)
    w = TlogWriter(tmp_path / "gap.tlog")
    for i in range(10):
        data = mavlink.MAVLink_named_value_float_message(i, b"U1", 0.0).pack(ap)
        ap.seq = (ap.seq + 1) % 256
        if i not in (3, 4, 7):                       # three frames "lost" on the way
            w.write(data)
    w.close()
    log = extract(read_tlog(tmp_path / "gap.tlog"))
    assert log.lost_frames == 3 and any("3 of the vehicle's frames" in n for n in log.notes)
