"""The truth estimator (--estimator truth, the paper's Assumption 3) is exact.

Measured on the synthetic rectangle: position error < 1e-6 m (float round trip through
lat/lon), velocity/attitude/body rates identical, Euler rates equal to the truth's
finite-differenced Euler angles to 1e-6 rad/s.
"""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from autopilot.estimation import TruthEstimator, make_estimator
from autopilot.settings import load_estimator_config
from autopilot.topics import GroundTruth
from mqshared.rotations import euler_rates_from_body_rates, quat_from_euler
from test_est_synthetic import HOME, RECTANGLE, fly, record

CFG = load_estimator_config("configs/autopilot/estimator.yaml")


def truth_at(usec, p_W, euler, omega_B, v_W, home=HOME):
    lat, lon, alt = home.to_geodetic(*p_W)
    return GroundTruth(usec, quat_from_euler(*euler), omega_B, lat, lon, alt, v_W)


def test_one_sample_is_copied_exactly():
    est = make_estimator("truth", CFG)
    assert isinstance(est, TruthEstimator)
    assert est.estimate() is None and not est.ready and est.origin is None
    first = truth_at(1000, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    est.on_truth(first)
    assert est.ready and est.origin.lat_deg == HOME.lat_deg and est.origin.alt_m == HOME.alt_m
    euler = (0.1, -0.2, 2.5)
    omega = (0.3, -0.1, 0.7)
    t = truth_at(5000, (4.0, -3.0, -2.5), euler, omega, (0.8, 0.1, -0.2))
    est.on_truth(t)
    e = est.estimate()
    assert e.time_usec == 5000 and e.valid
    assert e.p_W_m == pytest.approx((4.0, -3.0, -2.5), abs=1e-6)
    assert (e.v_W_m_s, e.q_WB, e.omega_B_rad_s) == (t.v_W_m_s, t.q_WB, omega)
    assert e.euler_rad == pytest.approx(euler, abs=1e-12)
    assert e.euler_rate_rad_s == pytest.approx(euler_rates_from_body_rates(euler, omega), abs=1e-12)


def test_a_whole_flight_matches_the_truth():
    rec = record(RECTANGLE, seed=1)
    out = fly(make_estimator("truth", CFG), rec)
    tr = rec.truth
    assert np.abs(out["p"] - tr.p_W).max() < 1e-6
    assert np.abs(out["v"] - tr.v_W).max() == 0.0
    assert np.abs(out["q"] - tr.q_WB).max() == 0.0
    assert np.abs(out["euler"] - tr.euler).max() < 1e-9
    h = 1e-5

    def euler(t):
        return Rotation.from_matrix(RECTANGLE.rotation(t)).as_euler("ZYX")[:, ::-1]
    d_euler = (euler(tr.t_s + h) - euler(tr.t_s - h)) / (2 * h)
    assert np.abs(out["euler_rate"] - d_euler).max() < 1e-6


def test_sensors_do_not_move_it_and_a_restart_resets_the_origin():
    est = make_estimator("truth", CFG)
    est.on_truth(truth_at(10_000, (1.0, 2.0, -3.0), (0, 0, 0), (0, 0, 0), (0, 0, 0)))
    origin = est.origin
    rec = record(RECTANGLE, seed=1)
    est.on_sensor(rec.sensors[5])
    est.on_gps(rec.gps[25])
    assert est.estimate().p_W_m == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    moved = truth_at(20_000, (1.0, 2.0, -3.0), (0, 0, 0), (0, 0, 0), (0, 0, 0), home=HOME)
    est.on_truth(moved)
    assert est.origin == origin
    # Time going back: the sim restarted with its vehicle at home, which becomes the origin.
    est.on_truth(truth_at(0, (0.0, 0.0, 0.0), (0, 0, math.pi / 2), (0, 0, 0), (0, 0, 0)))
    assert est.origin == HOME and est.estimate().p_W_m == pytest.approx((0, 0, 0), abs=1e-9)
