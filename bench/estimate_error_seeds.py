"""Benchmark (not a test): the EKF's position-estimate error over Task 1 per noise seed, beside
the bound that seed's own GPS noise sets.

Flown: configs/scenarios/task1_rigid_ekf.yaml over the seeds as a campaign (the campaign
engine, in-process transport), each run's report.json ``estimate_error_iae``
(ground/report.py: LOCAL_POSITION_NED minus the truth in the vehicle's frame, IAE per NED
axis over the 30 s from the mission start, m s).

Bound (N, E): what a filter reaches on the same seed if it knew the vehicle's motion exactly
except for the IMU's own white noise - the Kalman filter per horizontal axis on the errors
of (position, velocity, acceleration), fed that seed's GPS position and velocity noise
(sim/sensors.py draws it from the seed whatever the flight does, so a still SensorSuite
gives the flight's own noise), with the accelerometer's noise and g times the gyro's
(the tilt it leaves) as its process noise, from configs/sim/default.yaml, and its origin the
mean of the first ``origin_fixes`` fixes, as the EKF's. The flight's coupling (attitude, yaw)
only adds to it, so no estimator of these sensors does much better than this column (on
average: on one draw another filter may be luckier). "at rest" is the same filter also told
that the velocity is zero until the mission starts (the vehicle sits on the ground until
then; EKF2 fuses zero velocity at rest, our EKF does not).

    python bench/estimate_error_seeds.py [--seeds 1,...,10] [--workers N] [--out DIR]

LAST line: ``estimate_worst_ne_iae=<max over seeds of the north and east IAE, m s>``.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

from autopilot.settings import load_estimator_config
from ground.campaign import Campaign, Grid, plan_campaign
from ground.campaign_run import CampaignOptions, run_campaign
from ground.scenario import Expectations, load_scenario
from mqshared.names import ESTIMATE_AXES
from sim.app import DEFAULT_CONFIG
from sim.config import load_sim_config
from sim.physics.plant import PlantTruth
from sim.sensors import SensorSuite

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "configs" / "scenarios" / "task1_rigid_ekf.yaml"
ESTIMATOR = ROOT / "configs" / "autopilot" / "estimator.yaml"
TARGET_NE, TARGET_D = 1.5, 1.0          # issue 16's done-when, m s
_REST_VEL_VAR = 1e-8                      # (m/s)^2: a vehicle at rest on the ground
_STILL = PlantTruth(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0),
                    (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, -9.81), (0.0,) * 6, True, False, "")


def gps_noise(seed: int, seconds: float) -> np.ndarray:
    """Rows (t_s, pos N, pos E, vel N, vel E) of the seed's GPS noise (fix minus truth)."""
    cfg = load_sim_config(DEFAULT_CONFIG)
    suite = SensorSuite(cfg.sensors, cfg.home, np.random.default_rng(seed))
    rows = []
    for k in range(int(seconds * 1e6 / cfg.hil_period_usec) + 1):
        _, g = suite.sample(_STILL, k * cfg.hil_period_usec)
        if g is not None:
            n, e, _ = suite.origin.to_ned(g.lat_e7 * 1e-7, g.lon_e7 * 1e-7, g.alt_mm * 1e-3)
            rows.append((g.time_usec * 1e-6, n, e, g.vn_cm_s * 0.01, g.ve_cm_s * 0.01))
    # The fix at t = 0 comes before the vehicle's first IMU sample: the EKF never sees it.
    return np.array(rows[1:])


def bound_iae(noise: np.ndarray, t0_s: float, t1_s: float, origin_fixes: int,
              rest_until_s: float = 0.0) -> tuple[float, float]:
    """(N, E) IAE over [t0, t1] of the known-motion filter's position error (see the docstring);
    before ``rest_until_s`` it also knows the velocity is zero (the vehicle at rest)."""
    cfg = load_sim_config(DEFAULT_CONFIG)
    s, imu_dt = cfg.sensors, cfg.hil_period_usec * 1e-6
    q_vel = s.accel.noise_m_s2 ** 2 * imu_dt                   # m^2/s^3: velocity random walk
    q_acc = (9.81 * s.gyro.noise_rad_s) ** 2 * imu_dt          # tilt random walk, as acceleration
    r_pos, r_vel = s.gps.noise_horizontal_m ** 2, s.gps.noise_velocity_m_s ** 2
    out = []
    for axis in (0, 1):
        x, P = np.zeros(3), np.diag([1.0, 0.25, 0.03 ** 2])
        t_prev, fixes, errors = noise[0, 0], [], []
        for t, *row in noise:
            T = t - t_prev
            t_prev = t
            F = np.array(((1.0, T, 0.5 * T * T), (0.0, 1.0, T), (0.0, 0.0, 1.0)))
            x = F @ x
            P = F @ P @ F.T + np.diag((q_vel * T ** 3 / 3.0, q_vel * T, q_acc * T))
            meas = [(1, row[2 + axis], r_vel)]
            if t < rest_until_s:
                meas.append((1, 0.0, _REST_VEL_VAR))
            if len(fixes) < origin_fixes:
                fixes.append(row[axis])
                if len(fixes) == origin_fixes:            # the estimate is 0 at the origin: its error
                    x[0] = np.mean(fixes)                  # is the origin's (the mean noise)
                    P[0, :] = P[:, 0] = 0.0
                    P[0, 0] = r_pos / origin_fixes
            else:
                meas.append((0, row[axis], r_pos))
            for i, z, r in meas:
                ph = P[:, i].copy()
                S = ph[i] + r
                x = x + ph * ((z - x[i]) / S)
                P = P - np.outer(ph, ph) / S
            errors.append((t, x[0]))
        e = np.array(errors)
        inside = (e[:, 0] >= t0_s) & (e[:, 0] <= t1_s)
        out.append(float(np.trapezoid(np.abs(e[inside, 1]), e[inside, 0])))
    return out[0], out[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1,2,3,4,5,6,7,8,9,10")
    ap.add_argument("--workers", type=int, default=None, help="parallel runs (default: the core count)")
    ap.add_argument("--out", help="campaign directory (default: a new temporary one)")
    args = ap.parse_args(argv)
    try:
        seeds = tuple(int(s) for s in args.seeds.split(",") if s)
    except ValueError:
        print(f"estimate_error_seeds: --seeds {args.seeds!r}: expected integers separated by commas",
              file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="estimate_error_seeds_"))
    out.mkdir(parents=True, exist_ok=True)
    scn, _ = load_scenario(SCENARIO)
    campaign = Campaign(name="estimate_error_seeds", scenarios=(str(SCENARIO),), grid=Grid(seed=seeds),
                        success=Expectations(no_crash=True), scenario_expectations=False)
    result = run_campaign(plan_campaign(campaign, ROOT), CampaignOptions(out, args.workers),
                          stream=open(os.devnull, "w"))
    records = sorted(result["records"].values(), key=lambda r: r["params"]["seed"])
    origin_fixes = load_estimator_config(ESTIMATOR).origin_fixes
    t0, t1 = scn.start_at_s, scn.start_at_s + scn.duration_s
    print(f"{scn.name}: position estimate error IAE (m s) over the {scn.duration_s:g} s from the mission "
          f"start, per seed; target N, E <= {TARGET_NE:g}, D <= {TARGET_D:g}; campaign in {out}")
    print("| seed | north | east | down | bound north | bound east | at rest: north | east | within target |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|")
    worst = 0.0
    for r in records:
        seed = r["params"]["seed"]
        est = r.get("estimate_error_iae")
        noise = gps_noise(seed, t1 + 1.0)
        bounds = " | ".join(f"{v:.3f}" for v in bound_iae(noise, t0, t1, origin_fixes)
                            + bound_iae(noise, t0, t1, origin_fixes, rest_until_s=t0))
        if r.get("error") or est is None:
            print(f"| {seed} | - | - | - | {bounds} | ERROR: {r.get('error')} |")
            continue
        n, e, d = (est[a] for a in ESTIMATE_AXES)
        worst = max(worst, n, e)
        ok = n <= TARGET_NE and e <= TARGET_NE and d <= TARGET_D
        print(f"| {seed} | {n:.3f} | {e:.3f} | {d:.3f} | {bounds} | {'yes' if ok else 'NO'} |")
    print(f"estimate_worst_ne_iae={worst:.3f}")
    return 0 if all(not r.get("error") for r in records) else 1


if __name__ == "__main__":
    sys.exit(main())
