"""Benchmark (not a test): active fault tolerance (issue 10) measured over scenarios, seeds and faults.

Flies, in ONE process and without sockets, what mq-scenario flies (the sim from
sim.app.build_simulation, the vehicle autopilot.vehicle.Vehicle, the same encoded
HIL datagrams; bench/task1_seeds.py explains the set-up), on the Task 1 path
(configs/missions/task1_rectangle.yaml, mission start at 3 s sim time), with the
fault manager ACTIVE (--ftc: fast gains while healthy, fault-tolerant gains,
effectiveness-aware allocation, landing when hover is infeasible) or monitor-only
(today's behaviour with the estimate reported).

Per flight: IAE over 30 s from the mission start (ground/report.py's axes: truth
minus reference, phi/theta against 0, psi wrapped), crash, the largest tilt, the
landed state and the FDI figures per rotor: the first decision (delay after the
fault), the final estimate against the true beta, the time until
|beta_hat - beta| < 0.05 for good, and false alarms (a decision on a rotor
without a fault, or before its fault).

    python bench/ftc_campaign.py SUITE [--jobs 2]
SUITES: healthy, healthy_ekf, task1, task1_ekf, task1_ekf_ftc (FTC on only), task3, wind, survival,
survival_097_ekf (--seeds N), fdi, infeasible (see suites() below). Each row: the IAE, the largest tilt (deg),
the largest horizontal error from the path (m), done/open (the mission's last item begun), the end state.
LAST line: ``ftc_<suite>_failures=<n>`` (flights that broke what the suite checks).
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from autopilot.fdi.decision import RotorHealth  # noqa: E402
from autopilot.settings import load_settings  # noqa: E402
from autopilot.vehicle import Vehicle  # noqa: E402
from ground.missions_format import load_mission  # noqa: E402
from mqharness.lockstep import LockstepPair  # noqa: E402
from mqshared.airframe import load_airframe  # noqa: E402
from mqshared.names import AXES, TASK1_FAULTS as TASK1  # noqa: E402
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation  # noqa: E402
from sim.config import load_sim_config  # noqa: E402
from sim.faults import FaultEvent, FaultSchedule, PlantChange  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "configs" / "missions" / "task1_rectangle.yaml"
START_S = 3.0                       # the scenarios' start_at_s
TASK3 = ((10.0, 1.2, 1.2), (20.0, 1.0, 1.0))
WIND = {"SIM_WIND_SPD": 3.0, "SIM_WIND_DIR": 270.0, "SIM_WIND_TURB": 1.0, "SIM_DRAG_CDA": 0.05}
WINDOWS_S = (0.0, 15.0, 17.5, 20.0, 22.5, 25.0, 27.5, 30.0)     # --windows: IAE per mission-time window
WEAK_NM = 0.0197        # Task 1's weak roll/pitch torque: 0.05 l Kt W_max^2 (bench/ftc_authority_bound.py)


@dataclasses.dataclass(frozen=True)
class Job:
    label: str
    ftc: bool = True
    estimator: str = "truth"
    noise: bool = False
    seed: int = 1
    faults: tuple = ()
    plant_changes: tuple = ()
    wind: tuple = ()                     # sim parameter (name, value) pairs
    duration_s: float = 30.0
    run_s: float = 40.0


def fly(job: Job) -> dict:
    schedule = FaultSchedule(tuple(FaultEvent(START_S + t, m, b) for t, m, b in job.faults),
                             tuple(PlantChange(START_S + t, a, b) for t, a, b in job.plant_changes))
    airframe = load_airframe(DEFAULT_AIRFRAME)
    sim = build_simulation(load_sim_config(DEFAULT_CONFIG), airframe, "rigid",
                           schedule, job.seed, job.noise, wind=dict(job.wind))
    # the rotors' angular momentum h_z = JH sum s_i W_i (true speeds) and its gyroscopic torque
    # -omega x h = (-h_z q, h_z p, 0): --windows reports how far it exceeds the weak torque
    spin_jh = [airframe.rotor_inertia_kg_m2 * s for s in airframe.rotors.spin_sign]
    gyro_max, gyro_over_s = 0.0, 0.0          # after the first fault only
    t_fault = START_S + min((f[0] for f in job.faults), default=math.inf)
    vehicle = Vehicle(load_settings("at2fbc", job.estimator, autostart_at_s=START_S, ftc=job.ftc))
    if not vehicle.commander.set_mission(load_mission(MISSION)).ok:
        raise SystemExit("the vehicle refused the Task 1 mission")
    pair = LockstepPair(sim, vehicle)          # the in-process pair (mqharness), as a scenario flies it
    t_end = START_S + job.run_s
    rows, est_rows, decisions, texts = [], [], [], []
    tilt_max = err_max = 0.0
    prev = [RotorHealth.HEALTHY] * 6
    while sim.time_usec * 1e-6 <= t_end + 1e-9 and not sim.plant.crashed:
        truth, t = sim.plant.truth(), sim.time_usec * 1e-6      # what this period's HIL_SENSOR carries
        box = pair.step(0.0)
        texts += [line for line in box.log if line.startswith(("Motor", "FTC"))]
        rec = vehicle.last_step
        out, fdi = (rec.commander, rec.fault) if rec is not None else (None, None)
        if t >= START_S - 1e-9 and out is not None and out.armed:
            ref = out.reference
            rows.append((t, *np.subtract(truth.p_W_m, ref.p_W_m), *truth.euler_rad[:2],
                         math.remainder(truth.euler_rad[2] - ref.yaw_rad, 2.0 * math.pi)))
            err_max = max(err_max, math.hypot(rows[-1][1], rows[-1][2]))
            h_z = sum(a * w for a, w in zip(spin_jh, truth.rotor_speed_rad_s))
            gyro = max(abs(h_z * truth.omega_B_rad_s[0]), abs(h_z * truth.omega_B_rad_s[1]))
            if t >= t_fault:
                gyro_max = max(gyro_max, gyro)
                gyro_over_s += sim.period_usec * 1e-6 if gyro > WEAK_NM else 0.0
            if not truth.on_ground:
                tilt_max = max(tilt_max, math.acos(max(-1.0, min(1.0, math.cos(truth.euler_rad[0])
                                                                   * math.cos(truth.euler_rad[1])))))
        if fdi is not None:
            est_rows.append((t, *fdi.estimate.k))
            for i, h in enumerate(fdi.health):
                if h is not prev[i]:
                    decisions.append((t - START_S, i + 1, h.value))
            prev = list(fdi.health)
    a = np.array(rows)
    sel = a[:, 0] <= START_S + job.duration_s + 1e-9
    iae = {ax: float(np.trapezoid(np.abs(a[sel, i + 1]), a[sel, 0])) for i, ax in enumerate(AXES)}
    e = np.array(est_rows)
    win = []
    for lo, hi in zip(WINDOWS_S[:-1], WINDOWS_S[1:]):
        w = (a[:, 0] >= START_S + lo - 1e-9) & (a[:, 0] <= START_S + hi + 1e-9)
        win.append(tuple(float(np.trapezoid(np.abs(a[w, i]), a[w, 0])) for i in (1, 2)))
    return {"job": job, "iae": iae, "windows": win, "gyro_max_nm": gyro_max, "gyro_over_weak_s": gyro_over_s, "crashed": sim.plant.crashed, "crash": sim.plant.crash_reason,
            "tilt_max_deg": math.degrees(tilt_max), "err_max_m": err_max, "on_ground": sim.plant.truth().on_ground,
            "fdi": fdi_figures(job, e, decisions), "decisions": decisions, "texts": texts,
            "completed": out.mission_current + 1 >= out.mission_total}


def fdi_figures(job: Job, e: np.ndarray, decisions) -> dict:
    """Per rotor: true beta, final estimate, detection delay, time to |beta_hat - beta| < 0.05, false alarms."""
    out = {}
    t = e[:, 0] - START_S
    for m in range(1, 7):
        events = [(ft, b) for ft, mm, b in job.faults if mm == m]
        beta = events[-1][1] if events else 0.0
        t_fault = events[0][0] if events else None
        k_hat = e[:, m]
        err = np.abs((1.0 - k_hat) - beta)
        mine = [(td, h) for td, mm, h in decisions if mm == m]
        false = [d for d in mine if t_fault is None or d[0] < t_fault]
        delay = next((td - t_fault for td, h in mine if t_fault is not None and td >= t_fault), None)
        settle = None
        if t_fault is not None:
            after = t >= t_fault
            bad = np.nonzero(after & (err >= 0.05))[0]
            settle = 0.0 if bad.size == 0 else (float(t[bad[-1]] - t_fault) if bad[-1] + 1 < len(t) else None)
        out[m] = {"beta": beta, "beta_hat_final": float(1.0 - k_hat[-1]), "delay_s": delay,
                  "time_to_0.05_s": settle, "false_alarms": len(false)}
    return out


def _row(r: dict) -> str:
    j = r["job"]
    iae = " ".join(f"{r['iae'][a]:7.3f}" for a in AXES)
    state = "CRASH " + r["crash"] if r["crashed"] else ("landed" if r["on_ground"] else "airborne")
    fa = sum(f["false_alarms"] for f in r["fdi"].values())
    det = " ".join(f"m{m}:{f['delay_s']:.3f}s/b^{f['beta_hat_final']:.2f}" for m, f in r["fdi"].items()
                   if f["delay_s"] is not None)
    done = "done" if r["completed"] else "open"
    return (f"{j.label:38s} ftc={'on ' if j.ftc else 'off'} {iae}  tilt {r['tilt_max_deg']:5.1f}  "
            f"err {r['err_max_m']:6.2f} m  {done} {state:9s} "
            f"false {fa}  {det}")


def suites(seeds: int = 30):
    s = {}
    s["healthy"] = [Job(f"healthy truth ftc={f}", ftc=f) for f in (False, True)]
    s["task1"] = [Job("task1 truth", ftc=f, faults=TASK1) for f in (False, True)] + \
        [Job(f"task1 ekf seed {n}", ftc=f, estimator="ekf", noise=True, seed=n, faults=TASK1)
         for f in (False, True) for n in (1, 2, 3)]
    s["healthy_ekf"] = [Job(f"healthy ekf seed {n}", estimator="ekf", noise=True, seed=n) for n in range(1, seeds + 1)]
    s["task1_ekf"] = [Job(f"task1 ekf seed {n}", ftc=f, estimator="ekf", noise=True, seed=n, faults=TASK1)
                      for f in (True, False) for n in range(1, seeds + 1)]
    s["task1_ekf_ftc"] = [j for j in s["task1_ekf"] if j.ftc]
    s["task3"] = [Job("task3 truth", ftc=f, plant_changes=TASK3) for f in (False, True)]
    s["wind"] = [Job("healthy wind 3 m/s turb 1", ftc=f, wind=tuple(WIND.items())) for f in (False, True)] + \
        [Job("task1 wind 3 m/s turb 1", ftc=f, wind=tuple(WIND.items()), faults=TASK1) for f in (False, True)]
    s["survival"] = [Job(f"beta12={b} at {tf}", ftc=f, faults=((tf, 1, b), (tf, 2, b), (tf, 5, 0.5)))
                     for f in (False, True) for b in (0.9, 0.95, 0.97) for tf in (12.5, 15.0, 17.5, 22.5)]
    # beta1 = beta2 = 0.97 on the EKF over noise seeds, 60 s runs (the mission ends ~41 s after its start there)
    s["survival_097_ekf"] = [Job(f"beta12=0.97 at {tf} ekf seed {n}", ftc=f, estimator="ekf", noise=True, seed=n,
                                 faults=((tf, 1, 0.97), (tf, 2, 0.97), (tf, 5, 0.5)), run_s=60.0)
                             for f in (True, False) for n in range(1, seeds + 1) for tf in (12.5, 15.0, 17.5)]
    s["fdi"] = [Job(f"rotor {m} beta {b}", faults=((15.0, m, b),)) for m in (1, 2, 3, 4) for b in (0.3, 0.6, 0.9)] + \
        [Job(f"rotor {m} beta {b}", faults=((15.0, m, b),)) for m in (5, 6) for b in (0.2, 0.35, 0.5)] + \
        [Job(f"rotor {m} beta 1 (total)", faults=((15.0, m, 1.0),)) for m in (1, 5)]
    s["infeasible"] = [Job(f"rotor {m} lost", ftc=f, faults=((15.0, m, 1.0),)) for f in (False, True)
                       for m in (1, 2, 5, 6)] + \
        [Job("rotors 1+3 lost", ftc=f, faults=((15.0, 1, 1.0), (15.0, 3, 1.0))) for f in (False, True)]
    return s


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("suite", nargs="?", default="task1", choices=sorted(suites()),
                    help="which flights (default task1: Task 1 on truth, with and without FTC)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--texts", action="store_true", help="print the FDI/FTC texts of each flight")
    ap.add_argument("--seeds", type=int, default=30, help="noise seeds of healthy_ekf and task1_ekf* (1..N)")
    ap.add_argument("--windows", action="store_true",
                    help="also print x and y IAE per mission-time window and the rotors' gyroscopic torque")
    args = ap.parse_args(argv)
    jobs = suites(args.seeds)[args.suite]
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        results = list(pool.map(fly, jobs))
    print(f"suite {args.suite}: Task 1 path, IAE over 30 s from the mission start: " + " ".join(AXES))
    for r in results:
        print(_row(r))
        if args.windows:
            print("      x/y IAE per window: " + "  ".join(
                f"{lo:g}-{hi:g} s {x:.2f}/{y:.2f}" for (lo, hi), (x, y) in
                zip(zip(WINDOWS_S[:-1], WINDOWS_S[1:]), r["windows"])))
            print(f"      after the fault, gyroscopic roll/pitch torque |h_z p|, |h_z q|: max {r['gyro_max_nm']:.3f} N m, "
                  f"above the weak {WEAK_NM} N m for {r['gyro_over_weak_s']:.2f} s")
        if args.texts:
            for line in r["texts"]:
                print("      " + line)
    failures = sum(1 for r in results if r["crashed"] or r["tilt_max_deg"] > 60.0)
    print(f"ftc_{args.suite}_failures={failures}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
