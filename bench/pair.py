"""Benchmark: the SITL pair's real-time factor against the messaging floor, in one run.

Not a test. Measures, on this machine, back to back:
1. the FLOOR: what the MAVLink traffic alone costs per lockstep step - pymavlink
   pack + parse of one HIL_SENSOR and one HIL_ACTUATOR_CONTROLS and one UDP round
   trip between two processes, waiting the way the pair waits (UdpLink: a short
   busy-poll, then select). floor_rtf = 4 ms / median round trip.
2. the PAIR: `mq-scenario run` of the Task 1 scenario (1 kHz physics, 250 Hz
   control, EKF on sensors, AT2FBC, faults, the recorder writing the tlog),
   flat out; rtf = the sim's achieved sim seconds per wall second, and the
   command's whole wall time (start-up, 43 s of sim time: the 30 s window and
   the landing, and the report; no figures), and the same scenario flown for
   its 30 s window only (the issue's "30 s Task 1 scenario").
Repeats both ``--repeat`` times (the machine is noisy) and prints every figure,
then `rtf=<median> floor_rtf=<median>` as the LAST line.

  python bench/pair.py [--repeat 3] [--steps 5000]
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from mqshared.mavlink_ids import LOOPBACK, mavlink
from mqshared.udp_link import UdpLink

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "configs" / "scenarios" / "task1_rigid_ekf.yaml"
SPIN_S = 0.0005          # the same busy-poll the pair uses (sim/link/hil.py, autopilot/app.py)
PERIOD_S = 0.004


def _responder(port_queue, steps: int) -> None:
    link = UdpLink(bind=(LOOPBACK, 0), system_id=1, component_id=1)
    port_queue.put(link.local_address[1])
    answer = mavlink.MAVLink_hil_actuator_controls_message(0, [0.5] * 16, 129, 1)
    for _ in range(steps):
        datagrams = link.recv_datagrams(2.0, max_count=1, spin_s=SPIN_S)
        if not datagrams:
            return
        sensor = link.parse(datagrams[0][0])[0]
        answer.time_usec = sensor.time_usec
        link.send(answer)


def floor_us(steps: int) -> float:
    """Median wall time of one pack/send/parse round trip of the two hot messages."""
    ports = multiprocessing.Queue()
    child = multiprocessing.Process(target=_responder, args=(ports, steps), daemon=True)
    child.start()
    port = ports.get(timeout=10.0)
    link = UdpLink(bind=(LOOPBACK, 0), peer=(LOOPBACK, port), system_id=1, component_id=25)
    sensor = mavlink.MAVLink_hil_sensor_message(0, 0.1, 0.2, -9.8, 0.01, 0.02, 0.03, 0.2, 0.0, 0.4,
                                               965.0, 0.0, 470.0, 20.0, 0x1FFF, 0)
    times = []
    try:
        for i in range(steps):
            t0 = time.perf_counter()
            sensor.time_usec = i * 4000
            link.send(sensor)
            got = link.recv_datagrams(2.0, max_count=1, spin_s=SPIN_S)
            if not got:
                raise RuntimeError("floor responder stopped answering within 2 s")
            link.parse(got[0][0])
            times.append(time.perf_counter() - t0)
    finally:
        link.close()
        child.join(5.0)
    return statistics.median(times) * 1e6


def thirty_s_scenario(folder: Path) -> Path:
    """The Task 1 scenario flown for its 30 s IAE window only (run_s 30: 33 s of sim time,
    no landing, so without the mission_completed expectation), written into ``folder``."""
    scn = yaml.safe_load(SCENARIO.read_text())
    scn["mission"] = str((SCENARIO.parent / scn["mission"]).resolve())
    scn["run_s"] = scn["duration_s"]
    scn["expectations"].pop("mission_completed")
    path = folder / "task1_30s.yaml"
    path.write_text(yaml.safe_dump(scn))
    return path


def pair_rtf(scenario: Path = SCENARIO) -> tuple[float, float]:
    """(achieved real-time factor, wall s) of one flat-out scenario run; the wall
    time is the whole command's, from starting the interpreter to its exit."""
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "ground.scenario_cli", "run", str(scenario), "--out", out,
                               "--no-figures"], capture_output=True, text=True, timeout=300)
        wall_s = time.perf_counter() - t0
        report_path = Path(out) / "report.json"
        if not report_path.exists():
            raise RuntimeError(f"scenario run failed: {proc.stderr.strip().splitlines()[-1:]}")
        return json.loads(report_path.read_text())["rtf"], wall_s


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--steps", type=int, default=5000)
    args = p.parse_args()
    floors, rtfs, walls30 = [], [], []
    with tempfile.TemporaryDirectory() as folder:
        short = thirty_s_scenario(Path(folder))
        for k in range(args.repeat):
            f = floor_us(args.steps)
            floors.append(PERIOD_S * 1e6 / f)
            rtf, wall = pair_rtf()
            rtfs.append(rtf)
            walls30.append(pair_rtf(short)[1])
            print(f"run {k + 1}: floor {f:.1f} us/step (floor_rtf {floors[-1]:.1f}), pair rtf {rtf:.2f} "
                  f"(scenario wall {wall:.2f} s; 30 s scenario {walls30[-1]:.2f} s), "
                  f"ratio {rtf / floors[-1]:.2f}", flush=True)
    rtf, floor = statistics.median(rtfs), statistics.median(floors)
    print(f"median 30 s Task 1 scenario wall (start-up and report included) = {statistics.median(walls30):.2f} s")
    print(f"median ratio rtf/floor_rtf = {rtf / floor:.2f}")
    print(f"rtf={rtf:.2f} floor_rtf={floor:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
