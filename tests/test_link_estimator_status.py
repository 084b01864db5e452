"""The EKF's health over MAVLink: ESTIMATOR_STATUS, EKF_STATUS_REPORT, and STATUSTEXT on a reset."""
import math

from pymavlink.dialects.v20 import ardupilotmega as apm

from autopilot.link import telemetry
from autopilot.link.snapshot import VehicleSnapshot
from autopilot.link.streams import StreamScheduler
from mqshared.mavlink_ids import mavlink
from test_link_telemetry import run
from test_link_wire import VEHICLE, wire
from test_vehicle_hil import HilBench

ESTIMATOR_STATUS = mavlink.MAVLINK_MSG_ID_ESTIMATOR_STATUS
EKF_STATUS_REPORT = apm.MAVLINK_MSG_ID_EKF_STATUS_REPORT


def test_estimator_status_streams_at_2_hz_and_ekf_status_report_on_request():
    s = StreamScheduler(streamable=set(telemetry.BUILDERS))
    counts = run(s, 10.0)
    assert counts[ESTIMATOR_STATUS] == 20 and counts[EKF_STATUS_REPORT] == 0
    assert s.set_interval(EKF_STATUS_REPORT, 1_000_000) == mavlink.MAV_RESULT_ACCEPTED
    assert run(s, 5.0, start=10_000_000)[EKF_STATUS_REPORT] == 5


def test_no_health_no_message():
    snap = VehicleSnapshot(time_usec=1000)           # complementary / truth estimator
    assert telemetry.estimator_status(snap) is None and telemetry.ekf_status_report(snap) is None


def test_the_vehicle_on_the_ekf_reports_its_health():
    bench = HilBench("ekf")
    bench.step(round(3.6 / 0.004))
    est = bench.vehicle.estimator
    assert est.ready
    got = [wire(m, VEHICLE) for m in bench.sent("ESTIMATOR_STATUS")]
    assert got, "no ESTIMATOR_STATUS"
    last = got[-1]
    need = (mavlink.ESTIMATOR_ATTITUDE | mavlink.ESTIMATOR_VELOCITY_HORIZ | mavlink.ESTIMATOR_POS_HORIZ_ABS
            | mavlink.ESTIMATOR_POS_VERT_ABS)
    assert last.flags & need == need and not last.flags & mavlink.ESTIMATOR_GPS_GLITCH
    assert 0.0 < last.pos_horiz_accuracy < 0.2 and 0.0 < last.pos_vert_accuracy < 0.2
    assert 0.0 <= last.pos_horiz_ratio <= 1.0 and 0.0 <= last.vel_ratio <= 1.0
    # EKF_STATUS_REPORT from the same health, read as ArduPilot tools read it.
    report = telemetry.ekf_status_report(bench.vehicle.services.telemetry.last)
    data = report.pack(apm.MAVLink(None, *VEHICLE))
    back = apm.MAVLink(None, 0, 0).parse_buffer(data)[0]
    assert back.flags & apm.EKF_ATTITUDE and back.flags & apm.EKF_POS_HORIZ_ABS
    assert math.isclose(back.pos_horiz_variance, math.sqrt(last.pos_horiz_ratio), rel_tol=1e-5, abs_tol=1e-6)


def test_an_ekf_reset_is_told_in_a_statustext():
    bench = HilBench("ekf")
    bench.step(round(3.6 / 0.004))
    # The filter queues its resets as lines (tests/test_est_eskf.py makes real ones).
    bench.vehicle.estimator._events.append("EKF: position N reset by +10.0 after 5 s rejected")
    bench.step(1)
    assert "EKF: position N reset by +10.0 after 5 s rejected" in bench.texts()
    assert any("position N reset" in line for line in bench.log)
