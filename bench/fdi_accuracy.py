"""Benchmark (not a test): how well the rotor-effectiveness estimator finds single rotor faults (issue 10).

Flies the Task 1 path (bench/ftc_campaign.py's in-process pair, rigid plant) with ONE
fault at 15 s after the mission start and checks the issue's FDI accuracy targets:
- a partial loss (beta 0.3-0.9 on a peripheral rotor 1-4, 0.2-0.5 on a coaxial rotor 5, 6):
  the estimate comes within 0.05 of the true beta within 2 s, for good
  (``time_to_0.05_s`` of bench/ftc_campaign.py: after it, |beta_hat - beta| < 0.05 to the end);
- a total loss (beta 1): the rotor is declared LOST within 0.2 s.
The flight's state comes from truth (``--estimator truth``: what is measured is the FDI, not the
EKF), the FDI reads the raw IMU with the sensor noise ON (seed ``--seed``), and the vehicle is
monitor-only (FTC off, the default) unless ``--ftc``. Each flight ends 4 s after the fault.

    python bench/fdi_accuracy.py [--jobs 2] [--ftc] [--seed 1] [--no-noise]
Prints one row per fault, then the LAST line ``fdi_accuracy_failures=<n>`` (faults that miss their target).
"""
from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor

from ftc_campaign import Job, fly

FAULT_S = 15.0
PERIPHERAL_BETAS = (0.3, 0.45, 0.6, 0.75, 0.9)
COAXIAL_BETAS = (0.2, 0.3, 0.4, 0.5)
SETTLE_S = 2.0          # partial loss: within 0.05 by then
LOST_S = 0.2            # total loss: declared lost by then


def jobs(ftc: bool, seed: int, noise: bool) -> list[Job]:
    faults = [(m, b) for m in (1, 2, 3, 4) for b in PERIPHERAL_BETAS] + \
        [(m, b) for m in (5, 6) for b in COAXIAL_BETAS] + [(m, 1.0) for m in range(1, 7)]
    return [Job(f"rotor {m} beta {b}", ftc=ftc, noise=noise, seed=seed, faults=((FAULT_S, m, b),),
                duration_s=FAULT_S + 4.0, run_s=FAULT_S + 4.0) for m, b in faults]


def verdict(r: dict) -> tuple[str, bool]:
    (_, m, beta), = r["job"].faults
    f = r["fdi"][m]
    lost = next((td - FAULT_S for td, mm, h in r["decisions"] if mm == m and h == "lost" and td >= FAULT_S), None)
    before = sum(1 for td, _, _ in r["decisions"] if td < FAULT_S)
    others = sum(1 for td, mm, _ in r["decisions"] if td >= FAULT_S and mm != m)
    if beta >= 1.0:
        ok = lost is not None and lost <= LOST_S + 1e-9
        what = f"lost after {lost:.3f} s" if lost is not None else "never declared lost"
    else:
        settle = f["time_to_0.05_s"]
        ok = settle is not None and settle <= SETTLE_S
        what = f"within 0.05 after {settle:.3f} s" if settle is not None else "not within 0.05 at the end"
    delay = f["delay_s"]
    first = f"first decision {delay:.3f} s" if delay is not None else "no decision"
    crash = f", CRASH {r['crash']}" if r["crashed"] else ""
    # A partial fault put on another rotor is a wrong answer; after a total loss the vehicle may
    # tumble and the other rotors' decisions are reported, not judged.
    ok = ok and before == 0 and (beta >= 1.0 or others == 0)
    return (f"rotor {m} beta {beta:4.2f}: beta_hat {f['beta_hat_final']:.3f}, {first}, {what}, "
            f"alarms before the fault {before}, on other rotors after it {others}{crash}  "
            f"{'ok' if ok else 'MISS'}"), ok


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--ftc", action="store_true", help="fly with the fault manager active (default: monitor only)")
    ap.add_argument("--seed", type=int, default=1, help="sensor noise seed")
    ap.add_argument("--no-noise", action="store_true", help="noise-free IMU")
    args = ap.parse_args(argv)
    todo = jobs(args.ftc, args.seed, not args.no_noise)
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        results = list(pool.map(fly, todo))
    print(f"FDI accuracy, Task 1 path, one fault at {FAULT_S:g} s, truth state, IMU noise "
          f"{'off' if args.no_noise else f'seed {args.seed}'}, FTC {'on' if args.ftc else 'off'}; "
          f"targets: partial within 0.05 in {SETTLE_S:g} s and on no other rotor, total lost in {LOST_S:g} s, no alarm before the fault")
    failures = 0
    for r in results:
        line, ok = verdict(r)
        failures += not ok
        print(line)
    print(f"fdi_accuracy_failures={failures}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
