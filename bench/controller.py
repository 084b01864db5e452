"""Benchmark (not a test): median cost of one controller step plus allocation, per controller.

Feeds each controller a seeded sequence of hover-neighbourhood states and times
update() + Allocator.allocate() with time.perf_counter_ns, step by step, after a
warm-up. The machine is shared (other processes steal the CPU in bursts), so the
steps are timed in BLOCKS blocks and the figure is the lowest block median, with
the median over all steps alongside. Prints one line per controller and, LAST,
``at2fbc_step_us=<lowest block median>`` (the AT2FBC step: four IT2 systems with
exact KM, adaptive laws and allocation), with the FDI step beside it just before
(``fdi_step_us``: the rotor-effectiveness estimator and the fault manager, one
control period of autopilot/fault_manager.py on the same seeded hover states, the
IMU being their body rates and a hover specific force; issue 10's budget is 30 us).
Run: python bench/controller.py
"""
from __future__ import annotations

import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from autopilot.allocation import Allocator
from autopilot.control import make_controller
from autopilot.settings import load_gains
from mqshared.names import CONTROLLERS
from autopilot.topics import Reference, StateEstimate
from mqshared.airframe import load_airframe
from mqshared.rotations import quat_from_euler

ROOT = Path(__file__).resolve().parents[1]
STEPS = 20000
WARMUP = 2000
BLOCKS = 6


def inputs(n: int, seed: int = 7):
    """n (estimate, reference) pairs near hover, from a seeded generator."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        e = rng.normal(0.0, [0.2, 0.2, 0.1, 0.05, 0.05, 0.1, 0.3, 0.3, 0.2, 0.1, 0.1, 0.1])
        eul = (float(e[3]), float(e[4]), 0.2 + float(e[5]))
        rates = (float(e[9]), float(e[10]), float(e[11]))
        est = StateEstimate(k * 4000, (float(e[0]), float(e[1]), -3.0 + float(e[2])),
                            (float(e[6]), float(e[7]), float(e[8])), quat_from_euler(*eul), eul, rates, rates)
        ref = Reference(k * 4000, (0.0, 0.0, -3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.2)
        out.append((est, ref))
    return out


def step_us(name: str, data) -> tuple[float, float]:
    """(lowest block median, overall median) of one step, in microseconds."""
    nominal = load_airframe(ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
    ctl = make_controller(name, nominal, load_gains(name))
    alloc = Allocator(nominal)
    update, allocate = ctl.update, alloc.allocate
    clock = time.perf_counter_ns
    times = []
    for k, (est, ref) in enumerate(data):
        t0 = clock()
        allocate(update(k * 0.004, 0.004, est, ref))
        times.append(clock() - t0)
    timed = times[WARMUP:]
    size = len(timed) // BLOCKS
    blocks = [statistics.median(timed[i * size:(i + 1) * size]) for i in range(BLOCKS)]
    return min(blocks) / 1000.0, statistics.median(timed) / 1000.0


def bank_us(data) -> tuple[float, float]:
    """Lowest block medians of one IT2FuzzyBank evaluation (four 25-rule systems, exact KM):
    evaluate() (fresh arrays) and evaluate_normalised() on the bank's own theta, as the AT2FBC calls it."""
    from autopilot.control.fuzzy import IT2FuzzyBank
    bank = IT2FuzzyBank(np.array([[5.0, 2.0], [0.5, 2.0], [0.5, 2.0], [np.pi, 2.0]]))
    theta = np.random.default_rng(3).normal(size=(4, 25))
    bank.theta[...] = theta
    clock = time.perf_counter_ns
    general, fast = [], []
    for est, _ in data:
        x = (est.p_W_m[2], est.v_W_m_s[2], *est.euler_rad[:2], *est.euler_rate_rad_s[:2],
             est.euler_rad[2], est.euler_rate_rad_s[2])
        xa = np.array(x)
        u = [min(max(v * s, -1.0), 1.0) for v, s in zip(x, bank.inv_scales)]
        t0 = clock()
        bank.evaluate(xa, theta)
        t1 = clock()
        bank.evaluate_normalised(u, bank.theta)
        fast.append(clock() - t1)
        general.append(t1 - t0)

    def lowest_block(times):
        timed = times[WARMUP:]
        size = len(timed) // BLOCKS
        return min(statistics.median(timed[i * size:(i + 1) * size]) for i in range(BLOCKS)) / 1000.0
    return lowest_block(general), lowest_block(fast)


def fdi_us(data) -> tuple[float, float]:
    """(lowest block median, overall median) of one FaultManager step + command, in microseconds."""
    from autopilot.fault_manager import FaultManager
    nominal = load_airframe(ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
    fm = FaultManager(nominal, 0.004, active=True)
    alloc = Allocator(nominal)
    ctl = make_controller("at2fbc", nominal, load_gains("at2fbc"))
    cmds = [alloc.allocate(ctl.update(k * 0.004, 0.004, est, ref)).w_cmd_rad_s for k, (est, ref) in enumerate(data)]
    rng = np.random.default_rng(11)
    accel = [(float(a), float(b), -9.81 + float(c)) for a, b, c in rng.normal(0.0, 0.05, (len(data), 3))]
    step, command = fm.step, fm.command
    clock = time.perf_counter_ns
    times = []
    for k, (est, _) in enumerate(data):
        gyro = est.omega_B_rad_s
        t0 = clock()
        step(k * 4000, gyro, accel[k], True)
        command(cmds[k])
        times.append(clock() - t0)
    timed = times[WARMUP:]
    size = len(timed) // BLOCKS
    blocks = [statistics.median(timed[i * size:(i + 1) * size]) for i in range(BLOCKS)]
    return min(blocks) / 1000.0, statistics.median(timed) / 1000.0


def main() -> int:
    data = inputs(STEPS)
    general, fast = bank_us(data)
    print(f"IT2 fuzzy bank, 4 systems x 25 rules, exact KM: {general:.1f} us per evaluate(), "
          f"{fast:.1f} us per evaluate_normalised() (the controller's call)")
    results = {name: step_us(name, data) for name in CONTROLLERS}
    for name, (best, overall) in results.items():
        print(f"{name:8s} step+allocation: median {best:6.1f} us (lowest of {BLOCKS} block medians), "
              f"{overall:6.1f} us over all steps")
    fdi_best, fdi_all = fdi_us(data)
    print(f"FDI (effectiveness estimator + fault manager): median {fdi_best:6.1f} us (lowest of {BLOCKS} "
          f"block medians), {fdi_all:6.1f} us over all steps; budget 30 us")
    print(f"fdi_step_us={fdi_best:.1f}")
    print(f"at2fbc_step_us={results['at2fbc'][0]:.1f}")
    return 0 if all(math.isfinite(v) for r in results.values() for v in r) else 1


if __name__ == "__main__":
    sys.exit(main())
