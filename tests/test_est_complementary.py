"""The complementary estimator (--estimator complementary, the baseline) on synthetic flights with known truth.

Measured with the sim's default sensors, seeds 1-10, errors from the end of the 3 s
on-ground start (mean / worst of the 10 seeds):
  rectangle (Task 1 shape, 0.8 m/s, 9 deg peak tilt): tilt RMS 0.30/0.40 deg, yaw RMS
  0.18/0.32 deg, horizontal position RMS 0.06/0.08 m, vertical 0.09/0.19 m, velocity RMS
  0.030/0.035 m/s; hover, yaw turn and tilted rest within the same bounds.
The tilt floor is the accelerometer bias (0.05 m/s^2 / g = 0.29 deg, unobservable);
without it tilt RMS is 0.19 deg. Position errors include the origin's own averaging
error (20 fixes: 0.07 m horizontal, 0.11 m vertical 1-sigma), since truth is expressed
in the estimator's frame. Gravity-only tilt (no GPS aiding) in the rectangle: 0.80 deg
RMS, 1.9 deg max, velocity RMS 0.063 m/s. GPS lost for 5 s in a corner: 0.29-0.64 m
drift (seeds 1-3), back under 0.18 m 3 s later.
"""
import dataclasses
import functools

import numpy as np
import pytest

from autopilot.estimation import ComplementaryEstimator, make_estimator
from autopilot.settings import load_estimator_config
from test_est_synthetic import (HOVER, RECTANGLE, REST_S, TILTED, YAW_TURN, errors, fly,
                                record, tilt_and_yaw_error_deg)

CFG = load_estimator_config("configs/autopilot/estimator.yaml")
BOUNDS = {"tilt_rms": 0.6, "tilt_max": 1.2, "yaw_rms": 0.5, "yaw_max": 0.8, "pos_h_rms": 0.12,
          "pos_z_rms": 0.3, "pos_max": 0.4, "vel_rms": 0.06, "vel_max": 0.15}


@functools.lru_cache(maxsize=None)
def recording(name, seed=1, **kw):
    flight = {"rect": RECTANGLE, "hover": HOVER, "yaw": YAW_TURN, "tilted": TILTED}[name]
    return record(flight, seed=seed, **kw)


def run(rec, cfg=CFG, **kw):
    est = make_estimator("complementary", cfg)
    return est, fly(est, rec, **kw)


@pytest.mark.parametrize("name", ["rect", "hover", "yaw", "tilted"])
def test_errors_on_synthetic_flights(name):
    rec = recording(name)
    est, out = run(rec)
    err = errors(rec, out, est.origin, REST_S)
    over = {k: round(err[k], 3) for k, bound in BOUNDS.items() if err[k] >= bound}
    assert not over, f"{name}: {over} (all: {err})"
    assert out["valid"][rec.truth.t_s >= REST_S].all()


def test_gps_aiding_removes_the_manoeuvre_tilt_error():
    rec = recording("rect")
    gravity_only = dataclasses.replace(CFG, gps_aid_max_gap_s=0.05, att_gps_coast_s=0.0)
    est_g, out_g = run(rec, gravity_only)
    est_a, out_a = run(rec)
    tilt_g = errors(rec, out_g, est_g.origin, REST_S)["tilt_rms"]
    tilt_a = errors(rec, out_a, est_a.origin, REST_S)["tilt_rms"]
    assert tilt_g > 0.6 and tilt_a < 0.5 * tilt_g      # measured 0.80 and 0.27 deg


def test_starts_invalid_and_becomes_ready_after_init_and_origin():
    rec = recording("hover")
    est = make_estimator("complementary", CFG)
    assert est.estimate() is None and est.origin is None and not est.ready
    states = []
    for k, s in enumerate(rec.sensors[:600]):
        est.on_sensor(s)
        if k in rec.gps:
            est.on_gps(rec.gps[k])
        e = est.estimate()
        states.append("none" if e is None else "valid" if e.valid else "attitude")
    # Attitude after init_time_s (1 s = 250 samples), origin after 20 fixes (k = 0, 25, .., 475).
    assert states[:250] == ["none"] * 250
    assert states[250:475] == ["attitude"] * 225
    assert states[475:] == ["valid"] * 125
    assert est.ready and est.origin.lat_deg == pytest.approx(35.7, abs=1e-5)
    assert abs(est.origin.alt_m - 470.0) < 0.3


def test_gps_dropout_drift_is_bounded_and_recovers():
    t0, t1 = REST_S + 8.0, REST_S + 13.0           # through the x -> y corner
    rec = recording("rect", gps_off=((t0, t1),))
    est, out = run(rec)
    t = rec.truth.t_s
    during = errors(rec, out, est.origin, t0, t1)
    after = errors(rec, out, est.origin, t1 + 3.0)
    assert during["pos_max"] < 1.0 and during["vel_max"] < 0.4 and during["tilt_max"] < 1.0
    assert after["pos_max"] < 0.3
    # Valid while the last fix is younger than pos_valid_timeout_s (5 s), then not until GPS is back.
    last_fix = max(k for k in rec.gps if t[k] < t0) * 0.004
    assert out["valid"][(t >= t0) & (t < last_fix + 4.9)].all()
    assert not out["valid"][(t > last_fix + 5.1) & (t < t1)].any()
    assert out["valid"][t > t1 + 0.2].all()


@pytest.mark.parametrize("missing", ["mag", "baro", "gps"])
def test_missing_sensors_are_handled(missing):
    rec = recording("rect", **{missing: False})
    est, out = run(rec)
    after = rec.truth.t_s >= REST_S
    if missing == "gps":
        assert est.origin is None and not out["valid"].any()
        assert np.isfinite(out["q"][after]).all()
        return
    err = errors(rec, out, est.origin, REST_S)
    assert out["valid"][after].all()
    assert err["tilt_rms"] < 0.6 and err["pos_h_rms"] < 0.15
    if missing == "mag":          # heading starts at 0 (true here) and runs on the gyro
        assert err["yaw_max"] < 2.0
    else:                          # vertical from GPS alone (0.5 m noise)
        assert err["pos_z_rms"] < 0.5 and err["vel_rms"] < 0.08


def test_without_gps_the_attitude_still_uses_gravity_at_rest():
    rec = recording("tilted", gps=False)
    _, out = run(rec)
    m = rec.truth.t_s >= REST_S
    tilt, yaw = tilt_and_yaw_error_deg(out["q"][m], rec.truth.q_WB[m])
    assert np.sqrt(np.mean(tilt ** 2)) < 0.5 and np.sqrt(np.mean(yaw ** 2)) < 0.5


def test_a_repeated_sample_is_ignored_and_time_going_back_resets():
    rec = recording("hover")
    once, twice = make_estimator("complementary", CFG), make_estimator("complementary", CFG)
    for k, s in enumerate(rec.sensors[:1000]):
        once.on_sensor(s)
        twice.on_sensor(s)
        twice.on_sensor(s)                      # a lockstep resend
        if k in rec.gps:
            once.on_gps(rec.gps[k])
            twice.on_gps(rec.gps[k])
            twice.on_gps(rec.gps[k])
    assert once.estimate() == twice.estimate()
    twice.on_sensor(rec.sensors[10])            # the sim restarted
    assert twice.estimate() is None and twice.origin is None and not twice.ready


def test_gps_before_or_after_the_sensor_sample_is_the_same_quality():
    rec = recording("rect")
    est, out = run(rec, gps_first=True)
    err = errors(rec, out, est.origin, REST_S)
    assert err["tilt_rms"] < BOUNDS["tilt_rms"] and err["pos_h_rms"] < BOUNDS["pos_h_rms"]


def test_euler_rates_match_the_truth():
    rec = recording("rect")
    _, out = run(rec)
    tr = rec.truth
    d_euler = np.gradient(np.unwrap(tr.euler, axis=0), tr.t_s, axis=0)
    m = tr.t_s >= REST_S
    rms = np.sqrt(np.mean((out["euler_rate"][m] - d_euler[m]) ** 2, axis=0))
    assert (rms < 0.006).all(), rms                 # gyro noise is 0.003 rad/s


def test_a_persistent_gps_jump_is_rejected_then_followed():
    rec = recording("hover")
    jumped = dict(rec.gps)
    t_jump = REST_S + 10.0
    for k, g in rec.gps.items():
        if k * 0.004 >= t_jump:
            jumped[k] = dataclasses.replace(g, lat_deg=g.lat_deg + 20.0 / 111_000.0)
    est, out = run(dataclasses.replace(rec, gps=jumped))
    t = rec.truth.t_s
    x = out["p"][:, 0]
    x_before = x[t < t_jump][-1]
    # gate_reset_count = 10 rejected fixes (1 s): held, then restarted at the new position.
    assert abs(x[(t > t_jump) & (t < t_jump + 0.9)] - x_before).max() < 0.2
    assert abs(x[t > t_jump + 3.0] - x_before - 20.0).max() < 0.6


def test_configure_keeps_the_state_and_changes_the_gains():
    rec = recording("hover")
    est = make_estimator("complementary", CFG)
    assert isinstance(est, ComplementaryEstimator)
    for k, s in enumerate(rec.sensors[:1000]):
        est.on_sensor(s)
        if k in rec.gps:
            est.on_gps(rec.gps[k])
    before = est.estimate()
    est.configure(dataclasses.replace(CFG, att_kp_tilt=1.0, gps_vel_sigma_m_s=0.1))
    assert est.estimate() == before and est.ready
    assert est.attitude.kp_tilt == 1.0 and est.config.gps_vel_sigma_m_s == 0.1


def test_same_seed_same_estimates():
    rec = recording("yaw")
    _, a = run(rec)
    _, b = run(rec)
    assert all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
