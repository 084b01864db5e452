"""Benchmark (not a test): AT2FBC on the paper's Task 1 with real sensors, over noise seeds.

Flies what `mq-scenario run configs/scenarios/task1_rigid_ekf.yaml --seed N` flies,
in ONE process and without sockets: the sim (sim.app.build_simulation, rigid plant,
sensors on, the scenario's fault schedule) and the vehicle (autopilot.vehicle.Vehicle:
estimator, commander + navigator on configs/missions/task1_rectangle.yaml, AT2FBC,
allocator) exchange the same encoded HIL datagrams the lockstep link carries
(bench/autopilot_step.py does the same for timing). 1 kHz physics, 250 Hz control,
mission autostart at 3 s sim time (the runner's start_at_s), faults at 3 + 15 s.

IAE over the 30 s from the mission start, as ground/report.py defines it: x, y, z
= the sim's true position (NED from the true start) minus the vehicle's reference,
phi and theta against zero (Eq. 27), psi = truth minus reference yaw, wrapped;
trapezoid on the 4 ms HIL grid (the report samples the tlog instead, so the two
differ in the third digit). Also the mean yaw error over the last 5 s
(``psi_off``: the offset the faults leave), the mission item in progress at its end,
and the estimator's own error, IAE over the same window (``est_n``, ``est_e``, ``est_d``,
m s): the estimate (what LOCAL_POSITION_NED carries) minus the truth expressed in the
estimator's frame: N, E about its origin (the mean of its first GPS fixes, so the
origin's own averaging error is not counted as an estimate error), D from the start (both
sensor estimators take their height from the baro, relative to where they started).
The N, E errors against truth about the sim's home (LOCAL_POSITION_NED beside
HIL_STATE_QUATERNION as they are, the origin's error included) are printed below the table.

    python bench/task1_seeds.py [--seeds 1,2,3,4,5] [--estimator ekf|complementary|truth]
        [--faults task1|none] [--plant-change task3] [--gains FILE] [--set NAME=VALUE ...]

Seeds run two at a time (2 cores). LAST line: ``task1_worst_y_iae=<max over seeds>``.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from autopilot.control import load_gains
from autopilot.settings import load_settings
from autopilot.vehicle import Vehicle
from ground.missions_format import load_mission
from mqshared.airframe import load_airframe
from mqshared.mavlink_ids import SIM_COMPONENT, SYSTEM_ID, mavlink
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import load_sim_config
from sim.faults import FaultEvent, FaultSchedule, PlantChange
from sim.link.codec import Encoder, split_actuator_controls

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "configs" / "missions" / "task1_rectangle.yaml"
START_S = 3.0                       # ground/scenario.py start_at_s default
DURATION_S = 30.0
AXES = ("x", "y", "z", "phi", "theta", "psi")
EST_AXES = ("est_n", "est_e", "est_d")
TASK1_FAULTS = ((15.0, 1, 0.95), (15.0, 2, 0.95), (15.0, 5, 0.5))     # DESIGN 6
TASK3_CHANGES = ((10.0, 1.2, 1.2), (20.0, 1.0, 1.0))                   # task3_rigid_truth.yaml


@dataclasses.dataclass(frozen=True)
class Job:
    seed: int = 1
    estimator: str = "ekf"
    faults: tuple = TASK1_FAULTS
    plant_changes: tuple = ()
    gains: str | None = None                  # a gains file, default configs/controllers/at2fbc.yaml
    overrides: tuple = ()                     # (field, value) pairs on top of the file
    model: str = "rigid"
    noise: bool = True
    duration_s: float = DURATION_S


@dataclasses.dataclass(frozen=True)
class Result:
    seed: int
    iae: dict
    max_abs: dict
    psi_off: float            # mean yaw error over the last 5 s of the window, rad
    est_iae: dict             # estimate - truth, IAE per NED axis (module docstring), m s
    crashed: bool
    item: str                 # MISSION_CURRENT seq / total at the end of the window


def schedule(job: Job) -> FaultSchedule:
    return FaultSchedule(
        tuple(FaultEvent(START_S + t, m, b) for t, m, b in job.faults),
        tuple(PlantChange(START_S + t, ms, js) for t, ms, js in job.plant_changes))


def wire_items(items):
    """The items as the vehicle stores them after an upload: MISSION_ITEM_INT carries
    param1..4 and z as float32 (x, y are already integers), e.g. yaw 0.2 rad arrives
    as 0.2000000030 rad; without this the flight differs from the pair's by millimetres."""
    f32 = np.float32
    return tuple(dataclasses.replace(it, param1=float(f32(it.param1)), param2=float(f32(it.param2)),
                                     param3=float(f32(it.param3)), param4=float(f32(it.param4)),
                                     z=float(f32(it.z))) for it in items)


def fly(job: Job) -> Result:
    """One scenario flight, in-process; see the module docstring."""
    sim = build_simulation(load_sim_config(DEFAULT_CONFIG), load_airframe(DEFAULT_AIRFRAME),
                           model=job.model, schedule=schedule(job), seed=job.seed, noise=job.noise)
    settings = load_settings("at2fbc", job.estimator, gains=job.gains, autostart_at_s=START_S)
    if job.overrides:
        gains = dataclasses.replace(settings.gains, **dict(job.overrides))
        settings = dataclasses.replace(settings, gains=gains)
    vehicle = Vehicle(settings)
    if not vehicle.commander.set_mission(wire_items(load_mission(MISSION))).ok:
        raise SystemExit("the vehicle refused the Task 1 mission")
    enc = Encoder(mavlink.MAVLink(None, SYSTEM_ID, SIM_COMPONENT))
    armed_bit = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    t_end = START_S + job.duration_s
    rows, est_rows, home_in_est = [], [], None
    while sim.time_usec * 1e-6 <= t_end + 1e-9 and not sim.plant.crashed:
        truth, reading, gps = sim.sense()
        parts = [enc.hil_sensor(reading)]
        if gps is not None:
            parts.append(enc.hil_gps(gps))
        parts.append(enc.hil_state_quaternion(reading.time_usec, truth, *sim.sensors.truth_geodetic(truth)))
        box = vehicle.on_hil_datagram(b"".join(parts), 0.0)
        found, _ = split_actuator_controls(box.hil[0])
        _, _, controls, mode = found[0]
        t = sim.time_usec * 1e-6
        out = vehicle._out
        if t >= START_S - 1e-9 and out is not None and out.armed:
            ref = out.reference
            rows.append((t, *np.subtract(truth.p_W_m, ref.p_W_m), *truth.euler_rad[:2],
                         math.remainder(truth.euler_rad[2] - ref.yaw_rad, 2.0 * math.pi)))
            est = vehicle._estimate
            if home_in_est is None:
                home = sim.sensors.origin
                n, e, _ = vehicle.estimator.origin.to_ned(home.lat_deg, home.lon_deg, home.alt_m)
                home_in_est = (n, e, 0.0)
            dp = np.subtract(est.p_W_m, truth.p_W_m)
            est_rows.append((t, dp[0] - home_in_est[0], dp[1] - home_in_est[1], dp[2], dp[0], dp[1]))
        sim.advance(sim.command_from_controls(controls[:6], bool(mode & armed_bit)))
    a = np.array(rows)
    t = a[:, 0]
    iae = {ax: float(np.trapezoid(np.abs(a[:, i + 1]), t)) for i, ax in enumerate(AXES)}
    max_abs = {ax: float(np.max(np.abs(a[:, i + 1]))) for i, ax in enumerate(AXES)}
    last = t >= t[-1] - 5.0
    out = vehicle._out
    e = np.array(est_rows)
    est_iae = {ax: float(np.trapezoid(np.abs(e[:, i + 1]), e[:, 0]))
               for i, ax in enumerate(EST_AXES + ("est_n_home", "est_e_home"))}
    return Result(job.seed, iae, max_abs, float(np.mean(a[last, 6])), est_iae, sim.plant.crashed,
                  f"{out.mission_current}/{out.mission_total}")


def _parse_value(text: str):
    try:
        v = float(text)
    except ValueError:
        raise SystemExit(f"--set: {text!r} is not a number") from None
    return int(v) if v.is_integer() and "." not in text and "e" not in text.lower() else v


def table(results: list[Result]) -> str:
    head = "| seed | " + " | ".join(AXES + EST_AXES) + " | psi_off (rad) | max |x| | max |y| | result |"
    lines = [head, "|---" * (len(AXES) + len(EST_AXES) + 5) + "|"]
    for r in results:
        state = "CRASHED" if r.crashed else f"item {r.item}"
        lines.append(f"| {r.seed} | " + " | ".join(f"{r.iae[a]:.3f}" for a in AXES)
                     + " | " + " | ".join(f"{r.est_iae[a]:.3f}" for a in EST_AXES)
                     + f" | {r.psi_off:+.4f} | {r.max_abs['x']:.2f} | {r.max_abs['y']:.2f} | {state} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1,2,3,4,5")
    ap.add_argument("--estimator", choices=("ekf", "complementary", "truth"), default="ekf")
    ap.add_argument("--faults", choices=("task1", "none"), default="task1")
    ap.add_argument("--plant-change", choices=("none", "task3"), default="none")
    ap.add_argument("--model", choices=("rigid", "paper"), default="rigid")
    ap.add_argument("--gains", help="AT2FBC gains file (default configs/controllers/at2fbc.yaml)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override one AT2FBC gain field (repeatable)")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    try:
        seeds = [int(s) for s in args.seeds.split(",") if s]
        overrides = tuple((k, _parse_value(v)) for k, _, v in (s.partition("=") for s in args.set))
        fields = {f.name for f in dataclasses.fields(load_gains("at2fbc", args.gains))}
        unknown = [k for k, _ in overrides if k not in fields]
        if unknown:
            raise ValueError(f"--set: unknown AT2FBC gain {unknown[0]!r}")
    except ValueError as exc:
        print(f"task1_seeds: {exc}", file=sys.stderr)
        return 2
    noise = args.estimator != "truth"
    jobs = [Job(seed, args.estimator, TASK1_FAULTS if args.faults == "task1" else (),
                TASK3_CHANGES if args.plant_change == "task3" else (), args.gains, overrides,
                args.model, noise) for seed in seeds]
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        results = list(pool.map(fly, jobs))
    print(f"AT2FBC, Task 1 path, faults {args.faults}, plant change {args.plant_change}, "
          f"{args.model} plant, {args.estimator}; IAE over {DURATION_S:g} s from the mission start"
          + (f"; overrides {dict(overrides)}" if overrides else ""))
    print(table(results))
    worst = {a: max(r.iae[a] for r in results) for a in AXES}
    print("worst: " + " ".join(f"{a} {worst[a]:.3f}" for a in AXES))
    print("estimate error, worst: " + " ".join(f"{a} {max(r.est_iae[a] for r in results):.3f}"
                                               for a in EST_AXES))
    home = [(r.est_iae["est_n_home"], r.est_iae["est_e_home"]) for r in results]
    print("estimate N, E against truth about the sim's home (the origin's error included): "
          + ", ".join(f"{n:.2f}/{e:.2f}" for n, e in home))
    print(f"task1_worst_y_iae={worst['y']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
