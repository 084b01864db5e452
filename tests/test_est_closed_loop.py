"""AT2FBC flies the paper's Task 1 on the sensor estimator (the EKF), fed by the SIM's own sensor models.

This checks the estimator against the other side's conventions (sim/sensors.py:
specific-force sign, magnetic field, ISA baro, GPS wire units) rather than against
this package's own synthetic data, and measures what the estimator costs in
tracking. The loop is in-process: plant (1 kHz RK4) -> SensorSuite -> estimator ->
AT2FBC (250 Hz) -> allocator -> plant, without any MAVLink link; the vehicle waits
3 s on the ground (estimator initialisation) before the Task 1 reference starts.

Measured 2026-12-20, no faults, IAE over the 30 s of Task 1 (x, y, z in m s; psi in rad s),
tracking error = true position relative to the true start (the sim's home) - reference:
  truth estimator:        x 4.63  y 3.29  z 0.06  psi 0.11
  ekf, seeds 1/2/3:       x 4.89/5.68/4.99  y 4.85/5.30/3.18  z 0.42/0.35/0.39  psi 0.25/0.16/0.17
  complementary, 1/2/3:   x 5.32/5.38/5.07  y 4.59/5.56/3.25  z 0.70/0.38/0.48  psi 0.21/0.19/0.17
Position estimate RMS error in the estimator's own frame (ekf, seed 1): 0.03, 0.03, 0.14 m;
the vertical is the GPS error of the origin's altitude (20 fixes, 1-sigma 0.11 m): both sensor
estimators take their height from the baro relative to the start, so measured against the
start (above) it does not show, but measured against HOME_POSITION it does. Horizontally the
origin's GPS error (1-sigma 7 cm) is real: the mission frame itself is shifted, which is most
of the x/y IAE increase.
"""
import math

import numpy as np
import pytest

from autopilot.allocation import Allocator
from autopilot.control import make_controller
from autopilot.estimation import make_estimator
from autopilot.settings import load_estimator_config, load_gains
from autopilot.topics import GroundTruth, Reference
from mqshared.airframe import load_airframe
from mqshared.metrics import integrate_abs
from sim.config import load_sim_config
from sim.physics.models import make_plant
from sim.sensors import SensorSuite

from closed_loop import feed_sensors

WAIT_S = 3.0
HIL_DT_S = 0.004


def task1(t_s: float) -> Reference:
    """DESIGN 6 Task 1 (piecewise linear), starting at t = 0."""
    def ramp(t0, t1, a, b):
        u = min(1.0, max(0.0, (t_s - t0) / (t1 - t0)))
        return a + (b - a) * u, (b - a) / (t1 - t0) if 0.0 < u < 1.0 else 0.0
    x, vx = ramp(15.0, 20.0, 4.0, 0.0) if t_s > 15.0 else ramp(5.0, 10.0, 0.0, 4.0)
    y, vy = ramp(20.0, 25.0, 3.0, 0.0) if t_s > 20.0 else ramp(10.0, 15.0, 0.0, 3.0)
    z, vz = ramp(0.0, 5.0, 0.0, -3.0)
    return Reference(round(t_s * 1e6), (x, y, z), (vx, vy, vz), (0.0, 0.0, 0.0), 0.2)


def fly_task1(estimator: str, seed: int = 1):
    sim = load_sim_config("configs/sim/default.yaml")
    suite = SensorSuite(sim.sensors, sim.home, np.random.default_rng(seed))
    est = make_estimator(estimator, load_estimator_config("configs/autopilot/estimator.yaml"))
    nominal = load_airframe("configs/autopilot/nominal_airframe.yaml")
    ctl, alloc = make_controller("at2fbc", nominal, load_gains("at2fbc")), Allocator(nominal)
    plant = make_plant("rigid", load_airframe("configs/airframes/modified_quadrotor.yaml"), 0.001)
    plant.reset()
    cmd, rows = (0.0,) * 6, []
    n_wait, n_fly = round(WAIT_S / HIL_DT_S), round(30.0 / HIL_DT_S)
    for k in range(n_wait + n_fly + 1):
        usec = k * 4000
        tr = plant.truth()
        s, g = suite.sample(tr, usec)
        lat, lon, alt = suite.origin.to_geodetic(*tr.p_W_m)
        est.on_truth(GroundTruth(usec, tr.q_WB, tr.omega_B_rad_s, lat, lon, alt, tr.v_W_m_s))
        feed_sensors(est, usec, s, g)
        e = est.estimate()
        if k >= n_wait:
            assert e is not None and e.valid, f"{estimator} not ready after {WAIT_S} s"
            t = (k - n_wait) * HIL_DT_S
            ref = task1(t)
            cmd = alloc.allocate(ctl.update(t, HIL_DT_S, e, ref)).w_cmd_rad_s
            home_in_est = est.origin.to_ned(sim.home.lat_deg, sim.home.lon_deg, sim.home.alt_m)
            p_true = np.add(tr.p_W_m, home_in_est)
            rows.append((t, *np.subtract(tr.p_W_m, ref.p_W_m), *np.subtract(e.p_W_m, p_true),
                         math.remainder(tr.euler_rad[2] - 0.2, 2 * math.pi), *tr.euler_rad[:2],
                         *np.subtract(p_true, ref.p_W_m)))
        for _ in range(4):
            plant.step(cmd)
        assert not plant.crashed, plant.crash_reason
    a = np.array(rows)
    iae = {ax: integrate_abs(a[:, 0], a[:, i], a[0, 0], a[-1, 0])[0]
           for ax, i in (("x", 1), ("y", 2), ("z", 3), ("psi", 7), ("phi", 8), ("theta", 9),
                         ("x_est_frame", 10), ("y_est_frame", 11), ("z_est_frame", 12))}
    est_rms = np.sqrt(np.mean(a[:, 4:7] ** 2, axis=0))
    return iae, est_rms


@pytest.mark.timeout(60)
def test_task1_on_the_ekf_tracks_like_on_truth():
    iae_truth, err_truth = fly_task1("truth")
    iae_ekf, err_ekf = fly_task1("ekf")
    assert err_truth.max() < 1e-6
    # Position estimate vs truth in the estimator's frame (origin averaging included).
    assert (err_ekf < [0.1, 0.1, 0.3]).all(), err_ekf
    more = {k: iae_ekf[k] - iae_truth[k] for k in ("x", "y", "z", "psi", "phi", "theta")}
    bounds = {"x": 2.0, "y": 2.5, "z": 1.0, "psi": 0.15, "phi": 0.1, "theta": 0.1}
    assert all(more[k] < bounds[k] for k in bounds), (iae_ekf, iae_truth)
