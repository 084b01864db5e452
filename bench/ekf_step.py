"""Benchmark (not a test): the navigation filter's cost per 4 ms control step, amortised.

Records the HIL_SENSOR / HIL_GPS stream the vehicle decodes while it flies the Task 1
mission in-process (sim.app.build_simulation seed 1, no faults, the EKF in the loop,
as bench/task1_seeds.py flies it), then replays that stream into fresh estimators
and times the replay: on_sensor every step, on_gps when a fix came, estimate() every
step (the controller's call) and health() every 25th step (the 10 Hz telemetry).
Amortised = total time / steps, so the 100 Hz covariance prediction and the
fusions are spread over the steps they serve. The machine is shared: the replay is
repeated and the medians are printed with their ranges, wall and CPU time (the
process's own, time.process_time: what a loaded machine inflates least).
LAST line: ``ekf_step_us=<median amortised CPU us per step, error-state EKF>``.

    python bench/ekf_step.py [--repeat 5] [--seconds 33]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from autopilot.estimation import make_estimator
from autopilot.settings import load_estimator_config, load_settings
from autopilot.topics import GpsSample
from autopilot.vehicle import Vehicle
from ground.missions_format import load_mission
from mqshared.airframe import load_airframe
from mqharness.lockstep import LockstepPair
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import load_sim_config

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "configs" / "missions" / "task1_rectangle.yaml"
CONFIG = ROOT / "configs" / "autopilot" / "estimator.yaml"


def record_stream(seconds: float) -> list:
    """[SensorSample | GpsSample], in the order the vehicle's estimator received them."""
    sim = build_simulation(load_sim_config(DEFAULT_CONFIG), load_airframe(DEFAULT_AIRFRAME),
                           model="rigid", seed=1)
    vehicle = Vehicle(load_settings("at2fbc", "ekf", autostart_at_s=3.0))
    if not vehicle.commander.set_mission(load_mission(MISSION)).ok:
        raise SystemExit("the vehicle refused the Task 1 mission")
    est = vehicle.estimator
    stream = []
    on_sensor, on_gps = est.on_sensor, est.on_gps

    def rec_sensor(s):
        stream.append(s)
        on_sensor(s)

    def rec_gps(g):
        stream.append(g)
        on_gps(g)

    est.on_sensor, est.on_gps = rec_sensor, rec_gps
    pair = LockstepPair(sim, vehicle)          # the in-process pair (mqharness), as a scenario flies it
    while sim.time_usec * 1e-6 < seconds and not sim.plant.crashed:
        pair.step(0.0)
    return stream


def replay_us(name: str, stream: list) -> tuple[float, float]:
    """Amortised (wall, CPU) microseconds per step of one replay into a fresh estimator."""
    est = make_estimator(name, load_estimator_config(CONFIG))
    health = getattr(est, "health", lambda: None)
    clock, cpu = time.perf_counter_ns, time.process_time_ns
    steps = 0
    t0, c0 = clock(), cpu()
    for m in stream:
        if isinstance(m, GpsSample):
            est.on_gps(m)
            continue
        est.on_sensor(m)
        est.estimate()
        if steps % 25 == 0:
            health()
        steps += 1
    return (clock() - t0) * 1e-3 / steps, (cpu() - c0) * 1e-3 / steps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=33.0)
    args = ap.parse_args(argv)
    stream = record_stream(args.seconds)
    n_gps = sum(isinstance(m, GpsSample) for m in stream)
    print(f"{len(stream) - n_gps} HIL_SENSOR steps ({n_gps} GPS fixes) "
          f"of Task 1, seed 1; replayed {args.repeat} times")
    medians = {}
    for name in ("complementary", "ekf"):
        runs = [replay_us(name, stream) for _ in range(args.repeat)]
        wall, cpu = [w for w, _ in runs], [c for _, c in runs]
        medians[name] = statistics.median(cpu)
        print(f"{name:>13}: {statistics.median(wall):6.1f} us/step wall (range {min(wall):.1f}-{max(wall):.1f}), "
              f"{medians[name]:6.1f} CPU (range {min(cpu):.1f}-{max(cpu):.1f})")
    print(f"ekf_step_us={medians['ekf']:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
