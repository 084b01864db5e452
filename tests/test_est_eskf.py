"""The error-state EKF (--estimator ekf) on synthetic flights with known truth, and its faults.

Sensors as the sim's defaults (test_est_synthetic.py). Measured, seed 1, errors from
the end of the 3 s on-ground start, with test_est_synthetic.errors (truth expressed in
the estimator's own frame):
  rectangle: tilt RMS 0.34 deg (the accelerometer bias, 0.3 deg, is barely observable),
  yaw RMS 0.16 deg, horizontal position RMS 0.07 m, velocity RMS 0.03 m/s.
The fault cases each say what they measured.
"""
import ast
import dataclasses
import functools
import math
from pathlib import Path

import numpy as np
import pytest

from autopilot.estimation import ErrorStateEkf, make_estimator
from autopilot.settings import load_estimator_config
from autopilot.estimation.eskf import BARO, CHANNELS, GPS_PN, MAG, N_STATES, POS
from test_est_synthetic import (HOME, HOVER, RECTANGLE, REST_S, TILTED, YAW_TURN, Flight, errors,
                                fly, record, tilt_and_yaw_error_deg)

CFG = load_estimator_config("configs/autopilot/estimator.yaml")
BOUNDS = {"tilt_rms": 0.8, "tilt_max": 1.5, "yaw_rms": 0.5, "yaw_max": 0.8, "pos_h_rms": 0.12,
          "pos_z_rms": 0.1, "pos_max": 0.4, "vel_rms": 0.05, "vel_max": 0.15}
SPIN_RAD_S = 15.0
# Spin-up over 1 s to 15 rad/s in hover at 3 m, held for 10 s.
SPIN = Flight(duration_s=REST_S + 14.0, legs=((), (), ((REST_S, -0.6), (REST_S + 5, 0.6))),
              yaw_rate_changes=((REST_S + 2.0, SPIN_RAD_S),))


@functools.lru_cache(maxsize=None)
def recording(name, seed=1, **kw):
    flight = {"rect": RECTANGLE, "hover": HOVER, "yaw": YAW_TURN, "tilted": TILTED, "spin": SPIN}[name]
    return record(flight, seed=seed, **kw)


def run(rec, cfg=CFG, **kw):
    est = make_estimator("ekf", cfg)
    return est, fly(est, rec, **kw)


def true_p_in_est_frame(rec, est):
    """Truth N, E in the estimator's frame (its origin is the GPS mean); D from the start:
    the height is the baro's, relative to where the vehicle started (eskf.py)."""
    home = np.array(est.origin.to_ned(*HOME.to_geodetic(0.0, 0.0, 0.0)))
    home[2] = 0.0
    return rec.truth.p_W + home


def eskf_errors(rec, out, est, t_from_s):
    """test_est_synthetic.errors, with the height error measured from the start."""
    err = errors(rec, out, est.origin, t_from_s)
    m = rec.truth.t_s >= t_from_s
    dp = out["p"][m] - true_p_in_est_frame(rec, est)[m]
    err["pos_z_rms"] = float(np.sqrt(np.mean(dp[:, 2] ** 2)))
    err["pos_max"] = float(np.linalg.norm(dp, axis=1).max())
    return err


@pytest.mark.parametrize("name", ["rect", "hover", "yaw", "tilted"])
def test_errors_on_synthetic_flights(name):
    rec = recording(name)
    est, out = run(rec)
    err = eskf_errors(rec, out, est, REST_S)
    over = {k: round(err[k], 3) for k, bound in BOUNDS.items() if err[k] >= bound}
    assert not over, f"{name}: {over} (all: {err})"
    assert out["valid"][rec.truth.t_s >= REST_S].all()
    assert isinstance(est, ErrorStateEkf) and est.resets == 0


def test_starts_invalid_then_ready_with_health():
    rec = recording("hover")
    est = make_estimator("ekf", CFG)
    assert est.estimate() is None and est.health() is None and not est.ready
    for k, s in enumerate(rec.sensors[:round(REST_S / 0.004)]):
        est.on_sensor(s)
        if k in rec.gps:
            est.on_gps(rec.gps[k])
    h = est.health()
    assert est.ready and est.estimate().valid and h.attitude_ok and h.pos_horiz_ok
    assert 0.0 < h.pos_horiz_accuracy_m < 0.15 and 0.0 < h.pos_vert_accuracy_m < 0.05
    assert not (h.gps_glitch or h.baro_fault or h.mag_fault) and h.resets == 0


def test_covariance_stays_symmetric_and_positive_definite_over_a_long_run():
    """Five minutes of a rectangle flown over and over while turning (75 000 IMU samples)."""
    legs = tuple(tuple((REST_S + 30.0 * i + t, dv) for i in range(10) for t, dv in axis)
                 for axis in ((((5, 0.8), (10, -0.8), (15, -0.8), (20, 0.8))),
                              (((10, 0.6), (15, -0.6), (20, -0.6), (25, 0.6))), ()))
    rec = record(Flight(duration_s=REST_S + 300.0, legs=legs, yaw_rate_changes=((REST_S, 0.3),)))
    est = make_estimator("ekf", CFG)
    worst_asym, min_eig = 0.0, math.inf
    for k, s in enumerate(rec.sensors):
        est.on_sensor(s)
        if k in rec.gps:
            est.on_gps(rec.gps[k])
        if k % 2500 == 1249 and est.origin is not None:
            P = est.P
            worst_asym = max(worst_asym, float(np.abs(P - P.T).max()))
            min_eig = min(min_eig, float(np.linalg.eigvalsh(P).min()))
    assert est.P.shape == (N_STATES, N_STATES)
    assert worst_asym == 0.0 and min_eig > 0.0, (worst_asym, min_eig)
    err = np.abs(est.estimate().p_W_m - true_p_in_est_frame(rec, est)[-1])
    assert err.max() < 0.3 and est.resets == 0, err


def test_a_15_rad_s_spin_in_hover():
    """Measured (seed 1), once spinning: attitude error max 1.2 deg (yaw 1.1, tilt 0.3 deg),
    position error max 0.12 m."""
    rec = recording("spin")
    est, out = run(rec)
    spinning = rec.truth.t_s >= REST_S + 3.0
    assert abs(rec.truth.omega_B[spinning, 2] - SPIN_RAD_S).max() < 1e-6
    tilt, yaw = tilt_and_yaw_error_deg(out["q"][spinning], rec.truth.q_WB[spinning])
    dp = np.linalg.norm(out["p"][spinning] - true_p_in_est_frame(rec, est)[spinning], axis=1)
    assert np.hypot(tilt, yaw).max() < 2.0 and dp.max() < 0.3, (tilt.max(), yaw.max(), dp.max())
    assert est.resets == 0


def nees_series(est_factory, rec, t_from_s):
    """Horizontal position NEES (2 dof) per GPS interval after t_from_s, and the error."""
    est = est_factory()
    p_true = None
    out = []
    for k, s in enumerate(rec.sensors):
        est.on_sensor(s)
        if k in rec.gps:
            est.on_gps(rec.gps[k])
        if k % 25 == 12 and rec.truth.t_s[k] >= t_from_s:
            if p_true is None:
                p_true = true_p_in_est_frame(rec, est)
            e = np.array(est.p[:2]) - p_true[k, :2]
            P = est.P[POS:POS + 2, POS:POS + 2]
            out.append((rec.truth.t_s[k], float(e @ np.linalg.solve(P, e)), float(np.hypot(*e))))
    return est, np.array(out)


def test_gps_lost_for_10_s_in_hover_dead_reckons_within_its_accuracy():
    """Measured, seeds 1-10: horizontal error after 10 s without GPS 0.42-1.33 m, NEES there
    0.2-2.3; the run's mean NEES 0.6-3.7, 2.0 over the ten seeds (2 dof: expected 2)."""
    t0 = REST_S + 8.0
    chi2_2_95 = 5.99
    for seed in (1, 2, 3):
        rec = record(HOVER, seed=seed, gps_off=((t0, t0 + 10.0),))
        est, nees = nees_series(lambda: make_estimator("ekf", CFG), rec, REST_S + 1.0)
        end = nees[(nees[:, 0] >= t0 + 9.9) & (nees[:, 0] < t0 + 10.0)]
        assert len(end) == 1 and end[0, 2] < 2.0 and end[0, 1] < chi2_2_95, end
        # The errors are correlated over the run (one origin error, one drift), so its
        # mean NEES is held to the bound of a single chi-square(2) draw.
        assert nees[:, 1].mean() < chi2_2_95, nees[:, 1].mean()
        assert est.resets == 0


def with_gps_offset(rec, t0, t1, dn_m, dd_m=0.0):
    """The recording with every GPS fix in [t0, t1) moved dn_m north and dd_m down."""
    gps = {}
    for k, g in rec.gps.items():
        if t0 <= rec.truth.t_s[k] < t1:
            n, e, d = HOME.to_ned(g.lat_deg, g.lon_deg, g.alt_msl_m)
            lat, lon, alt = HOME.to_geodetic(n + dn_m, e, d + dd_m)
            g = dataclasses.replace(g, lat_deg=lat, lon_deg=lon, alt_msl_m=alt)
        gps[k] = g
    return dataclasses.replace(rec, gps=gps)


def test_a_10_m_gps_glitch_is_rejected():
    """A 3 s jump of 10 m north: every fix rejected, the estimate moves < 0.2 m (measured 0.04)."""
    rec = recording("hover")
    t0 = REST_S + 8.0
    est, out = run(with_gps_offset(rec, t0, t0 + 3.0, 10.0))
    ref_est, ref_out = run(rec)
    during = (rec.truth.t_s >= t0) & (rec.truth.t_s < t0 + 3.5)
    jump = np.abs(out["p"][during, 0] - ref_out["p"][during, 0]).max()
    assert jump < 0.2, jump
    assert est.rejected[GPS_PN] == 30 and est.resets == 0 and not est.events()


def test_a_persistent_gps_jump_is_reset_to_and_told():
    rec = recording("hover")
    t0 = REST_S + 8.0
    est = make_estimator("ekf", CFG)
    glitched = with_gps_offset(rec, t0, math.inf, 10.0)
    told, health = [], []
    for k, s in enumerate(glitched.sensors):
        est.on_sensor(s)
        if k in glitched.gps:
            est.on_gps(glitched.gps[k])
            if est.health() is not None:
                health.append(est.health())
        told += est.events()
    assert any(h.gps_glitch and h.pos_horiz_ratio > 1.0 for h in health)
    assert est.resets >= 1 and any("position N reset" in m for m in told), told
    assert abs(est.p[0] - true_p_in_est_frame(rec, est)[-1, 0] - 10.0) < 0.3
    assert not health[-1].gps_glitch


def test_mag_interference_is_gated():
    """A 0.15 G east disturbance (27 deg of heading) for 10 s in hover: rejected, yaw error
    < 5 deg (measured 0.27 deg)."""
    rec = recording("hover")
    t0, t1 = REST_S + 8.0, REST_S + 18.0
    sensors = [dataclasses.replace(s, mag_B_gauss=tuple(np.add(s.mag_B_gauss, (0.0, 0.15, 0.0))))
               if t0 <= rec.truth.t_s[k] < t1 else s for k, s in enumerate(rec.sensors)]
    est, out = run(dataclasses.replace(rec, sensors=sensors))
    m = (rec.truth.t_s >= t0) & (rec.truth.t_s < t1)
    _, yaw = tilt_and_yaw_error_deg(out["q"][m], rec.truth.q_WB[m])
    assert yaw.max() < 5.0, yaw.max()
    assert est.rejected[MAG] > 900 and est.resets == 0


def test_a_stuck_baro_is_detected_and_the_gps_height_takes_over():
    rec = recording("hover")
    t0 = REST_S + 2.0                  # stuck while climbing
    frozen = next(s for k, s in enumerate(rec.sensors) if rec.truth.t_s[k] >= t0)
    sensors = [dataclasses.replace(s, abs_pressure_hpa=frozen.abs_pressure_hpa)
               if rec.truth.t_s[k] >= t0 else s for k, s in enumerate(rec.sensors)]
    est = make_estimator("ekf", CFG)
    told = []
    for k, s in enumerate(sensors):
        est.on_sensor(s)
        if k in rec.gps:
            est.on_gps(rec.gps[k])
        told += est.events()
    assert est.baro_stuck and est.health().baro_fault
    assert any("baro stuck" in m for m in told), told
    dz = est.p[2] - true_p_in_est_frame(rec, est)[-1, 2]
    assert abs(dz) < 0.5, dz


def test_same_seed_same_bits():
    rec = recording("rect")
    _, a = run(rec)
    _, b = run(rec)
    assert np.array_equal(a["p"], b["p"], equal_nan=True) and np.array_equal(a["q"], b["q"], equal_nan=True)


def test_a_repeated_sample_is_ignored_and_time_going_back_resets():
    rec = recording("hover")
    once, twice = make_estimator("ekf", CFG), make_estimator("ekf", CFG)
    for k, s in enumerate(rec.sensors[:1500]):
        for est, n in ((once, 1), (twice, 2)):
            for _ in range(n):
                est.on_sensor(s)
                if k in rec.gps:
                    est.on_gps(rec.gps[k])
    assert once.estimate() == twice.estimate()
    once.on_sensor(rec.sensors[10])
    assert once.estimate() is None and once.origin is None


def test_the_filter_calls_no_blas_and_no_numpy_transcendentals():
    src = Path("autopilot/estimation/eskf.py").read_text()
    tree = ast.parse(src)
    banned = {"dot", "matmul", "einsum", "linalg", "tensordot", "inner", "outer", "sin", "cos", "exp",
              "log", "arctan2", "tan", "arcsin", "arccos", "sqrt", "power"}
    bad = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.BinOp) and isinstance(n.op, ast.MatMult)]
    bad += [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr in banned
            and isinstance(n.value, ast.Name) and n.value.id == "np"]
    bad += [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr in {"dot", "matmul"}]
    assert not bad, bad
    assert len(CHANNELS) == 8 and BARO == CHANNELS.index("baro")


def fly_spinning_plant(rate_rad_s=SPIN_RAD_S, seed=1):
    """The sim's rigid plant and sensor models, the vehicle held level at 3 m and spun up to
    ``rate_rad_s`` (yaw drag fed forward) by a test-side controller on TRUTH, while the EKF
    runs on the sensors: hover from t = 0 (the filter initialises in the air), spin-up over
    4-6 s, held to 14 s. Returns per 4 ms step (t, q_est, q_true, p_est - p_true, omega_z)."""
    from autopilot.allocation import Allocator
    from autopilot.topics import Wrench
    from closed_loop import feed_sensors
    from mqshared.airframe import load_airframe
    from mqshared.rotations import rotate_world_to_body
    from sim.config import load_sim_config
    from sim.physics.models import make_plant
    from sim.sensors import SensorSuite
    af = load_airframe("configs/airframes/modified_quadrotor.yaml")
    sim = load_sim_config("configs/sim/default.yaml")
    suite = SensorSuite(sim.sensors, sim.home, np.random.default_rng(seed))
    alloc = Allocator(load_airframe("configs/autopilot/nominal_airframe.yaml"))
    plant = make_plant("rigid", af, 0.001)
    m, g = af.mass_kg, af.gravity_m_s2
    ix, iy, iz = af.inertia_kg_m2
    w_hover = alloc.allocate(Wrench(m * g, 0.0, 0.0, 0.0)).w_cmd_rad_s
    plant.reset(p_W_m=(0.0, 0.0, -3.0), rotor_speed_rad_s=w_hover)
    est = make_estimator("ekf", CFG)
    rows, cmd = [], w_hover
    for k in range(round(14.0 / 0.004)):
        usec = k * 4000
        tr = plant.truth()
        s, fix = suite.sample(tr, usec)
        feed_sensors(est, usec, s, fix)
        e = est.estimate()
        t = usec * 1e-6
        if e is not None and est.origin is not None:
            lat, lon, alt = suite.origin.to_geodetic(*tr.p_W_m)
            p_true = est.origin.to_ned(lat, lon, alt)
            rows.append((t, e.q_WB, tr.q_WB, np.subtract(e.p_W_m, p_true), tr.omega_B_rad_s[2], p_true[2]))
        # Test-side control on truth: level (gravity direction in the body), height, yaw rate.
        dx, dy, _ = rotate_world_to_body(tr.q_WB, (0.0, 0.0, 1.0))
        wx, wy, wz = tr.omega_B_rad_s
        r_ref = rate_rad_s * min(1.0, max(0.0, (t - 4.0) / 2.0))
        thrust = m * (g + 4.0 * (tr.p_W_m[2] + 3.0) + 3.0 * tr.v_W_m_s[2])
        wrench = Wrench(thrust, ix * (40.0 * dy - 12.0 * wx), iy * (-40.0 * dx - 12.0 * wy),
                        iz * 8.0 * (r_ref - wz) + af.angular_drag_n_m_s_rad[2] * wz)
        cmd = alloc.allocate(wrench).w_cmd_rad_s
        for _ in range(4):
            plant.step(cmd)
        assert not plant.crashed, plant.crash_reason
    return rows


def test_the_sim_plant_spinning_at_15_rad_s_in_hover():
    """Measured (seed 1), 8-14 s at 15 rad/s: attitude error max 0.60 deg, position
    error max 0.07 m (N, E in the filter's frame; D against its start height). The sim's
    gyro does not saturate (real ones: +-2000 deg/s = 35 rad/s); the magnetometer is sampled
    with the IMU, so there is no relative delay to compensate."""
    rows = fly_spinning_plant()
    t = np.array([r[0] for r in rows])
    spin = t >= 8.0
    q_est = np.array([r[1] for r in rows])[spin]
    q_true = np.array([r[2] for r in rows])[spin]
    rate = np.array([r[4] for r in rows])[spin]
    dp = np.array([r[3] for r in rows])
    dp[:, 2] -= dp[0, 2]                       # the baro's zero is the height where it started
    dp = dp[spin]
    ang = np.degrees(2.0 * np.arccos(np.clip(np.abs(np.sum(q_est * q_true, axis=1)), 0.0, 1.0)))
    err = np.linalg.norm(dp, axis=1)
    assert abs(rate - SPIN_RAD_S).max() < 0.5, (rate.min(), rate.max())
    assert ang.max() < 2.0 and err.max() < 0.3, (ang.max(), err.max(), np.abs(dp).max(axis=0))


def test_health_says_what_is_missing():
    rec = recording("hover", gps_off=((REST_S + 5.0, math.inf),))
    est, _ = run(rec)
    h = est.health()
    assert not h.vel_horiz_ok and not h.pos_horiz_ok and h.pos_vert_ok and h.vel_vert_ok
    assert h.pos_horiz_accuracy_m > 1.0 and not est.ready and not est.estimate().valid


def test_garbage_gps_is_never_reset_to():
    """Fixes scattered +-500 m for 10 s: all rejected, no reset (each jump differs from the
    last), the filter dead-reckons and takes the GPS back after."""
    rec = recording("hover")
    t0 = REST_S + 8.0
    rng = np.random.default_rng(7)
    gps = {}
    for k, g in rec.gps.items():
        if t0 <= rec.truth.t_s[k] < t0 + 10.0:
            n, e, d = HOME.to_ned(g.lat_deg, g.lon_deg, g.alt_msl_m)
            lat, lon, alt = HOME.to_geodetic(*(np.array([n, e, d]) + rng.uniform(-500, 500, 3)))
            g = dataclasses.replace(g, lat_deg=lat, lon_deg=lon, alt_msl_m=alt)
        gps[k] = g
    est, out = run(dataclasses.replace(rec, gps=gps))
    assert est.resets == 0 and est.rejected[GPS_PN] == 100
    dp = out["p"][-1, :2] - true_p_in_est_frame(rec, est)[-1, :2]
    assert np.hypot(*dp) < 0.3, dp
