"""Benchmark (not a test): the autopilot's step, in-process, per component, against the sim's plant.

Flies the Task 1 mission (configs/missions/task1_rectangle.yaml, autostart at 3 s, the
chosen estimator, AT2FBC) with the sim (sim.app.build_simulation, seed 1) and the
vehicle (autopilot.vehicle.Vehicle) in ONE process through the harness's lockstep
(mqharness/lockstep.py): no sockets, but the same encoded HIL datagrams the link carries. Times, with time.perf_counter_ns, the vehicle's whole
handling of one datagram (the autopilot step, telemetry included), the part of it
before the HIL_ACTUATOR_CONTROLS answer exists (``answer``: what the sim waits for in
lockstep; telemetry and AT2FBC's adaptive laws come after it) and, inside it, the
controller's update(), the allocator's allocate(), the commander's update() (with the
navigator) and the estimator's on_sensor(); the sim's share (sense, encode, advance)
is shown beside. The plant runs between steps as in the pair, so the caches are as
cold as the pair leaves them: these figures are higher than a tight loop's (the
wrappers add ~0.1 us per timed call). The machine is shared, so the flight is
repeated and each repeat's medians are printed with their range.
LAST line: ``autopilot_step_us=<median over repeats of the per-step median>``.

    python bench/autopilot_step.py [--steps 3000] [--repeat 5] [--estimator ekf|complementary|truth]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from autopilot.settings import load_settings
from autopilot.vehicle import Vehicle
from mqharness.lockstep import LockstepPair
from ground.missions_format import load_mission
from mqshared.airframe import load_airframe
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import load_sim_config

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "configs" / "missions" / "task1_rectangle.yaml"
PARTS = ("ctrl", "alloc", "cmdr", "est.on_sensor")


def _timed(vehicle: Vehicle, acc: dict[str, list[int]]) -> None:
    """Wrap the four components' step methods on this vehicle's instances."""
    clock = time.perf_counter_ns
    ctl, alloc, cmdr, est = vehicle.controller, vehicle.allocator, vehicle.commander, vehicle.estimator
    update, allocate, command, on_sensor = ctl.update, alloc.allocate, cmdr.update, est.on_sensor
    t_ctl, t_alloc, t_cmdr, t_est = (acc[p] for p in PARTS)

    def timed_update(t_s, dt_s, estimate, ref):
        t0 = clock()
        out = update(t_s, dt_s, estimate, ref)
        t_ctl.append(clock() - t0)
        return out

    def timed_allocate(wrench):
        t0 = clock()
        out = allocate(wrench)
        t_alloc.append(clock() - t0)
        return out

    def timed_command(t_s, estimate, thrust_n, now_wall_s):
        t0 = clock()
        out = command(t_s, estimate, thrust_n, now_wall_s)
        t_cmdr.append(clock() - t0)
        return out

    def timed_on_sensor(sample):
        t0 = clock()
        on_sensor(sample)
        t_est.append(clock() - t0)

    ctl.update, alloc.allocate, cmdr.update, est.on_sensor = (timed_update, timed_allocate,
                                                               timed_command, timed_on_sensor)


def fly(steps: int, estimator: str) -> dict[str, float]:
    """One flight of ``steps`` HIL periods; median microseconds per step and per part."""
    sim = build_simulation(load_sim_config(DEFAULT_CONFIG), load_airframe(DEFAULT_AIRFRAME), seed=1)
    vehicle = Vehicle(load_settings("at2fbc", estimator, autostart_at_s=3.0))
    result = vehicle.commander.set_mission(load_mission(MISSION))
    if not result.ok:
        raise SystemExit(f"mission refused: {result.reason}")
    acc: dict[str, list[int]] = {p: [] for p in PARTS + ("autopilot", "answer", "sim")}
    _timed(vehicle, acc)
    clock = time.perf_counter_ns
    on_hil_datagram = vehicle.on_hil_datagram
    t_vehicle = [0]                 # this period's vehicle time, ns (the sim's frames included)

    def timed_on_hil_datagram(data, now_wall_s, send_answer=None):
        t1 = clock()
        if send_answer is None:     # the sim's own frames (PARAM_VALUE, STATUSTEXT): no answer
            out = on_hil_datagram(data, now_wall_s)
        else:
            def answer(frame: bytes) -> None:
                # As autopilot/app.py sends it: the moment the HIL_ACTUATOR_CONTROLS exists.
                acc["answer"].append(clock() - t1)
                send_answer(frame)
            out = on_hil_datagram(data, now_wall_s, answer)
        t_vehicle[0] += clock() - t1
        return out

    vehicle.on_hil_datagram = timed_on_hil_datagram
    pair = LockstepPair(sim, vehicle)       # the harness's loop: the same bytes as the UDP pair
    for _ in range(steps):
        t_vehicle[0] = 0
        t0 = clock()
        pair.step(time.monotonic())
        acc["sim"].append(clock() - t0 - t_vehicle[0])
        acc["autopilot"].append(t_vehicle[0])
    if not acc["ctrl"]:
        raise SystemExit("the vehicle never flew: no controller steps to time")
    return {k: statistics.median(v) / 1000.0 for k, v in acc.items()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000, help="HIL periods per flight (4 ms each)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--estimator", choices=("ekf", "complementary", "truth"), default="ekf")
    args = ap.parse_args()
    if args.steps < 1000 or args.repeat < 1:
        print("need --steps >= 1000 (autostart is at 3 s) and --repeat >= 1", file=sys.stderr)
        return 2
    runs = []
    for k in range(args.repeat):
        r = fly(args.steps, args.estimator)
        runs.append(r)
        print(f"repeat {k + 1}: autopilot {r['autopilot']:6.1f} us (answer after {r['answer']:5.1f})  [" +
              "  ".join(f"{p} {r[p]:5.1f}" for p in PARTS) + f"]  sim {r['sim']:6.1f} us")
    print("median over repeats (min..max), us per call:")
    for p in ("autopilot", "answer") + PARTS + ("sim",):
        vals = [r[p] for r in runs]
        print(f"  {p:14s} {statistics.median(vals):6.1f}  ({min(vals):.1f}..{max(vals):.1f})")
    print(f"autopilot_step_us={statistics.median(r['autopilot'] for r in runs):.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
