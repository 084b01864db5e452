"""The attitude filter alone (autopilot/estimation/attitude.py) on synthetic flights with known truth.

Measured with the sim's default noise and biases (gravity tilt reference, no GPS;
errors after the first second, seed 1): tilted rest tilt RMS 0.32 deg (floor: the
0.05 m/s^2 accel bias / g = 0.29 deg), yaw RMS 0.14 deg; a 360 deg turn at 0.5 rad/s
tilt RMS 0.26 deg, yaw RMS 0.15 deg. From 30 deg roll + 60 deg yaw off (seed 2): under
2 deg for good after 10.3 s (tilt) and 12.4 s (yaw). Gyro bias from zero (seed 3):
error 5e-4 rad/s at 30 s, 1.4e-4 at 60 s, < 8e-5 over the last 10 s of 120 s.
"""
import math

import numpy as np
import pytest

from autopilot.settings import load_estimator_config
from autopilot.estimation.attitude import (TILT_GRAVITY, TILT_NONE, AttitudeFilter,
                                           attitude_from_vectors)
from mqshared.rotations import euler_from_quat, quat_from_euler, quat_multiply
from test_est_synthetic import (MAG_W_GAUSS, TILTED, YAW_TURN, Flight, Noise, record,
                                rms, tilt_and_yaw_error_deg)

CFG = load_estimator_config("configs/autopilot/estimator.yaml")


def make_filter(cfg=CFG, declination_deg=None):
    decl = cfg.mag_declination_deg if declination_deg is None else declination_deg
    return AttitudeFilter(cfg.att_kp_tilt, cfg.att_kp_yaw, cfg.att_ki_bias,
                          math.radians(cfg.att_bias_err_max_deg), cfg.att_accel_gate,
                          cfg.gravity_m_s2, math.radians(decl), cfg.gyro_bias_max_rad_s)


def run(filt, rec, source=TILT_GRAVITY):
    """Attitude estimates per sample (the filter is already reset)."""
    filt.set_tilt_source(source)
    q = np.empty((len(rec.sensors), 4))
    bias = np.empty((len(rec.sensors), 3))
    last = None
    for k, s in enumerate(rec.sensors):
        if last is not None:
            filt.update((s.time_usec - last) * 1e-6, s.gyro_B_rad_s, s.accel_B_m_s2)
        if s.mag_fresh:
            filt.correct_heading(s.mag_B_gauss)
        last = s.time_usec
        q[k], bias[k] = filt.q_WB, filt.gyro_bias_B_rad_s
    return q, bias


@pytest.mark.parametrize("euler_deg", [(0, 0, 0), (10, -8, 30), (-25, 15, -170), (5, 40, 95)])
def test_attitude_from_vectors_is_exact_for_ideal_vectors(euler_deg):
    phi, theta, psi = np.radians(euler_deg)
    q = quat_from_euler(phi, theta, psi)
    R = Flight(1.0, fixed_euler_rad=(phi, theta, psi)).rotation(np.zeros(1))[0]
    f_B = tuple(R.T @ [0.0, 0.0, -9.81])
    m_B = tuple(R.T @ MAG_W_GAUSS)
    got = attitude_from_vectors(f_B, m_B, 0.0)
    assert abs(abs(np.dot(got, q)) - 1.0) < 1e-12
    # Declination turns the heading by itself; no magnetometer means yaw 0.
    assert abs(euler_from_quat(attitude_from_vectors(f_B, m_B, 0.1))[2]
               - (psi + 0.1 + math.pi) % (2 * math.pi) + math.pi) < 1e-9
    phi0, theta0, psi0 = euler_from_quat(attitude_from_vectors(f_B, None, 0.0))
    assert (abs(phi0 - phi), abs(theta0 - theta), psi0) == pytest.approx((0, 0, 0), abs=1e-9)


@pytest.mark.parametrize("flight, tilt_rms_deg, yaw_rms_deg", [(TILTED, 0.45, 0.3), (YAW_TURN, 0.4, 0.3)])
def test_errors_from_the_truth_start(flight, tilt_rms_deg, yaw_rms_deg):
    rec = record(flight, seed=1)
    filt = make_filter()
    filt.reset(tuple(rec.truth.q_WB[0]), Noise().gyro_bias)   # as the estimator's still start
    q, _ = run(filt, rec)
    tilt, yaw = tilt_and_yaw_error_deg(q[250:], rec.truth.q_WB[250:])
    assert rms(tilt) < tilt_rms_deg and tilt.max() < 2.5 * tilt_rms_deg
    assert rms(yaw) < yaw_rms_deg and yaw.max() < 2.5 * yaw_rms_deg


def test_converges_from_a_wrong_initial_guess():
    rec = record(TILTED, seed=2)
    filt = make_filter()
    wrong = quat_multiply(quat_from_euler(0.0, 0.0, math.radians(60)),
                          quat_multiply(tuple(rec.truth.q_WB[0]), quat_from_euler(math.radians(30), 0, 0)))
    filt.reset(wrong, (0.0, 0.0, 0.0))
    q, _ = run(filt, rec)
    tilt, yaw = tilt_and_yaw_error_deg(q, rec.truth.q_WB)
    assert tilt[0] > 25.0 and yaw[0] > 50.0
    t = rec.truth.t_s
    t_tilt = t[np.nonzero(tilt > 2.0)[0][-1] + 1]
    t_yaw = t[np.nonzero(yaw > 2.0)[0][-1] + 1]
    # kp_tilt = 0.3/s and kp_yaw = 0.5/s: ln(30/2)/0.3 = 9 s, ln(60/2)/0.5 = 7 s, slower at
    # first where the cross product saturates (sin of the error) and the axes couple.
    assert 5.0 < t_tilt < 15.0 and 5.0 < t_yaw < 15.0
    assert tilt[t > t_tilt].max() < 2.0 and yaw[t > t_yaw].max() < 2.0


def test_learns_the_gyro_bias_from_zero():
    rest = Flight(duration_s=120.0)
    noise = Noise(gyro_bias=(0.002, -0.002, 0.0015))
    rec = record(rest, seed=3, noise=noise)
    filt = make_filter()
    filt.reset(tuple(rec.truth.q_WB[0]), (0.0, 0.0, 0.0))
    _, bias = run(filt, rec)
    err = np.abs(bias - noise.gyro_bias)
    assert err[0].max() == pytest.approx(0.002)
    assert err[-2500:].max() < 1.2e-4           # last 10 s
    # With no correction at all the filter keeps its bias (TILT_NONE and no magnetometer).
    filt.reset(tuple(rec.truth.q_WB[0]), (0.001, 0.0, 0.0))
    filt.set_tilt_source(TILT_NONE)
    for s in rec.sensors[:500]:
        filt.update(0.004, s.gyro_B_rad_s, s.accel_B_m_s2)
    assert filt.gyro_bias_B_rad_s == (0.001, 0.0, 0.0)


def test_a_wrong_declination_turns_the_heading_but_never_tilts():
    rec = record(TILTED, seed=4)
    filt = make_filter(declination_deg=20.0)
    filt.reset(tuple(rec.truth.q_WB[0]), (0.0, 0.0, 0.0))
    q, _ = run(filt, rec)
    tilt, _ = tilt_and_yaw_error_deg(q, rec.truth.q_WB)
    psi_est = np.array([euler_from_quat(tuple(x))[2] for x in q[-250:]])
    assert np.abs(psi_est - rec.truth.euler[-250:, 2] - math.radians(20.0)).max() < math.radians(1.0)
    assert tilt.max() < 1.0


def test_gravity_reference_is_gated_by_the_specific_force_norm():
    filt = make_filter()
    level = (1.0, 0.0, 0.0, 0.0)
    filt.reset(level, (0.0, 0.0, 0.0))
    # 5 deg of apparent tilt at 1.5 g (outside the 0.1 g gate): ignored.
    f = 1.5 * 9.81
    for _ in range(250):
        filt.update(0.004, (0.0, 0.0, 0.0), (f * math.sin(0.087), 0.0, -f * math.cos(0.087)))
    assert filt.q_WB == pytest.approx(level, abs=1e-12)
    # The same direction at 1 g pulls the pitch towards 5 deg at kp_tilt.
    for _ in range(250):
        filt.update(0.004, (0.0, 0.0, 0.0), (9.81 * math.sin(0.087), 0.0, -9.81 * math.cos(0.087)))
    theta = euler_from_quat(filt.q_WB)[1]
    assert theta == pytest.approx(0.087 * (1 - math.exp(-CFG.att_kp_tilt)), rel=0.05)


def test_a_magnetometer_that_stops_no_longer_turns_the_heading():
    rec = record(TILTED, seed=5)
    filt = make_filter(declination_deg=20.0)      # a large heading error while mag is alive
    filt.reset(tuple(rec.truth.q_WB[0]), Noise().gyro_bias)
    stop = 250
    for s in rec.sensors[:stop]:
        filt.update(0.004, s.gyro_B_rad_s, s.accel_B_m_s2)
        if s.mag_fresh:
            filt.correct_heading(s.mag_B_gauss)
    assert abs(filt.yaw_err_rad) > math.radians(5.0)
    psi_stop = euler_from_quat(filt.q_WB)[2]
    for s in rec.sensors[stop:stop + 1250]:      # 5 s without magnetometer samples
        filt.update(0.004, s.gyro_B_rad_s, s.accel_B_m_s2)
    assert filt.yaw_err_rad == 0.0
    # Held, the error would turn the heading at kp_yaw * 5 deg/s = 2.5 deg/s.
    assert abs(euler_from_quat(filt.q_WB)[2] - psi_stop) < math.radians(0.3)
