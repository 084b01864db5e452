"""The position estimate's error in the report (estimate_error_iae): a synthetic log with a
known answer, the frames (the vehicle's origin is not the true start), and a truth flight."""
import json

import pytest

from ground.flightlog import REPORT_MESSAGES, extract
from ground.report import estimate_error_iae, estimate_errors
from ground.scenario import Expectations, NedValues, judge_estimate
from ground.scenario_cli import main as scenario_main
from ground.tlog import TlogWriter, read_tlog
from mqshared.geo import GeoOrigin
from mqshared.mavlink_ids import SIM_COMPONENT, mavlink
from short_scenario import short_scenario

LAT0_E7, LON0_E7, ALT0_MM = 357058000, 45419000, 470000
START = GeoOrigin(LAT0_E7 * 1e-7, LON0_E7 * 1e-7, ALT0_MM * 1e-3)
# The vehicle's origin (HOME_POSITION) 60 degE7 (0.67 m) north, 30 degE7 west and 0.4 m above
# the true start, as a GPS-averaged origin may be: the start is at START_IN_HOME in the vehicle's frame.
HOME_E7 = (LAT0_E7 + 60, LON0_E7 - 30, ALT0_MM + 400)
HOME = GeoOrigin(HOME_E7[0] * 1e-7, HOME_E7[1] * 1e-7, HOME_E7[2] * 1e-3)
START_IN_HOME = HOME.to_ned(START.lat_deg, START.lon_deg, START.alt_m)
T_END = 10.0


def truth_e7(i):
    """Truth at sample i (50 Hz): two degE7 north and one east per sample, climbing 2 mm."""
    return LAT0_E7 + 2 * i, LON0_E7 + i, ALT0_MM + 2 * i


def est_error(t):
    """The estimate's error put in the synthetic log: N +0.2 m, E 0.1 (t - 4) m, D -0.05 m."""
    return 0.2, 0.1 * (t - 4.0), -0.05


def write_log(path):
    ap = mavlink.MAVLink(None, 1, 1)
    sim = mavlink.MAVLink(None, 1, SIM_COMPONENT)
    w = TlogWriter(path)
    w.write(mavlink.MAVLink_home_position_message(*HOME_E7, 0, 0, 0, [1, 0, 0, 0], 0, 0, 0).pack(ap))
    n_samples = int(T_END * 50) + 1
    for i in range(n_samples):
        t = i / 50
        lat, lon, alt = truth_e7(i)
        w.write(mavlink.MAVLink_hil_state_quaternion_message(
            round(t * 1e6), [1, 0, 0, 0], 0, 0, 0, lat, lon, alt, 0, 0, 0, 0, 0, 0, 0, 0).pack(sim))
        if 0 < i < n_samples - 1:
            # The estimate 8 ms after the truth (the telemetry's stagger): truth and error are
            # linear in time, so the report's interpolation onto the truth times is exact.
            te = t + 0.008
            n0, e0, _ = HOME.to_ned(*(v * 1e-7 for v in truth_e7(i)[:2]), alt * 1e-3)
            n1, e1, _ = HOME.to_ned(*(v * 1e-7 for v in truth_e7(i + 1)[:2]), alt * 1e-3)
            n, e = n0 + (n1 - n0) * 0.4, e0 + (e1 - e0) * 0.4
            d = -(2 * i + 0.8) * 1e-3                   # height relative to the true start
            dn, de, dd = est_error(te)
            w.write(mavlink.MAVLink_local_position_ned_message(
                round(te * 1000), n + dn, e + de, d + dd, 0, 0, 0).pack(ap))
    w.close()


@pytest.fixture(scope="module")
def tlog(tmp_path_factory):
    path = tmp_path_factory.mktemp("est") / "est.tlog"
    write_log(path)
    return path


def test_synthetic_estimate_error_has_the_known_iae(tlog):
    est = estimate_error_iae(extract(read_tlog(tlog)), 1.0, 9.0)
    # N: 0.2 m over 8 s; E: |0.1 (t - 4)| over 1..9 s = 0.1 (3^2 + 5^2) / 2; D: 0.05 m over 8 s.
    assert est["north"] == pytest.approx(1.6, abs=2e-3)
    assert est["east"] == pytest.approx(1.7, abs=2e-3)
    assert est["down"] == pytest.approx(0.4, abs=2e-3)


def test_the_truth_is_put_in_the_vehicles_frame(tlog):
    log = extract(read_tlog(tlog, REPORT_MESSAGES))
    assert log.start_in_home_m == pytest.approx(START_IN_HOME, abs=1e-9)
    assert START_IN_HOME[0] < -0.5 and START_IN_HOME[1] > 0.2      # the origin is far off
    t, err = estimate_errors(log)
    k = int(abs(t - 6.0).argmin())
    assert err[k] == pytest.approx(est_error(t[k]), abs=2e-3)   # float32 and degE7 on the wire


def test_no_estimate_no_number_and_the_expectation_fails(tmp_path, tlog):
    path = tmp_path / "truth_only.tlog"
    with TlogWriter(path) as w:
        for m in read_tlog(tlog):
            if m.get_type() != "LOCAL_POSITION_NED":
                w.write(m.get_msgbuf())
    assert estimate_error_iae(extract(read_tlog(path)), 1.0, 9.0) is None
    exp = Expectations(estimate_error_iae_max=NedValues(north=1.0, down=0.5))
    assert [c["passed"] for c in judge_estimate(exp, None)] == [False, False]
    checks = judge_estimate(exp, {"north": 0.9, "east": 9.0, "down": 0.6})
    assert [(c["name"], c["passed"]) for c in checks] == [("estimate_error_iae_max.north", True),
                                                          ("estimate_error_iae_max.down", False)]


def test_a_truth_flight_has_no_estimate_error(tmp_path):
    """The truth estimator's estimate is the truth: what the report finds is the wire's
    resolution (degE7, float32, the 8 ms stagger) only."""
    path = tmp_path / "s.yaml"
    path.write_text(short_scenario("short_truth",
                                   extra="expectations:\n  estimate_error_iae_max: {north: 0.02, east: 0.02, "
                                         "down: 0.02}\n"))
    out = tmp_path / "run"
    assert scenario_main(["run", str(path), "--out", str(out), "--no-figures"]) == 0
    r = json.loads((out / "report.json").read_text())
    assert r["passed"] and set(r["estimate_error_iae"]) == {"north", "east", "down"}
    assert all(0.0 <= v < 0.02 for v in r["estimate_error_iae"].values()), r["estimate_error_iae"]
