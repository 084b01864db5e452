"""Benchmark (not a test): the paper's Task 1 IAE table, flown in-process for every controller.

Task 1 (DESIGN 6): climb to 3 m over 0-5 s, the 4 m x 3 m rectangle over 5-25 s,
hold to 30 s, yaw reference 0.2 rad, start on the ground; faults at 15 s
(beta1 = beta2 = 0.95, beta5 = 0.5). IAE over 0-30 s per axis: x, y, z against the
reference, phi and theta against zero (Eq. 27), psi against its reference.
Truth state, no noise, 250 Hz control, 1 kHz physics (tests/closed_loop.py).

Rows: the five controllers with their default gains (configs/controllers/), the
AT2FBC in the paper's form (AT_MODEL = 0) and with Table 1's gains exactly
(configs/controllers/at2fbc_table1.yaml), on the rigid and the paper plant, with
and without the faults; and the paper's Table 3 for comparison. A lost flight
(crash) shows the time it was lost and the IAE up to then.
Run: python bench/task1_inprocess.py   (about 20 s on 2 cores)
"""
from __future__ import annotations

import dataclasses
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import closed_loop as cl  # noqa: E402  (tests/ is not a package)
from autopilot.settings import load_gains  # noqa: E402
from mqshared.names import CONTROLLERS  # noqa: E402

PAPER_TABLE3 = {  # Task 1, faulty (DESIGN 6)
    "AT2FBC (paper)": (1.4676, 1.6185, 0.1092, 0.1936, 0.1974, 0.0259),
    "GFDTSMC (paper)": (4.65, 3.720, 7.376, 0.125, 0.130, 10.03),
    "IBSMC (paper)": (5.813, 5.152, 9.220, 0.157, 0.16, 12.512),
    "BC (paper)": (7.267, 6.441, 11.525, 0.197, 0.20, 15.640),
}


def variants():
    rows = [(name, name, None) for name in CONTROLLERS]
    rows.append(("at2fbc paper form", "at2fbc", {"model_terms": 0}))
    rows.append(("at2fbc Table 1", "at2fbc", "table1"))
    return rows


def fly(job):
    label, name, change, model, faulty = job
    if change == "table1":
        gains = load_gains("at2fbc", ROOT / "configs" / "controllers" / "at2fbc_table1.yaml")
    elif change:
        gains = dataclasses.replace(load_gains(name), **change)
    else:
        gains = None
    f = cl.fly(name, model=model, faults=cl.TASK1_FAULTS if faulty else (), gains=gains)
    iae = f.iae()
    return label, model, faulty, f.crashed, float(f.t[-1]), [iae[a] for a in cl.AXES]


def main() -> int:
    jobs = [(label, name, change, model, faulty)
            for faulty in (True, False) for model in ("rigid", "paper") for label, name, change in variants()]
    with ProcessPoolExecutor(2) as pool:
        results = list(pool.map(fly, jobs))
    head = f"{'controller':20s} {'plant':6s} " + " ".join(f"{a:>8s}" for a in cl.AXES) + "  result"
    for faulty in (True, False):
        print(f"\nTask 1 IAE over 0-30 s, {'faults at 15 s (beta1 = beta2 = 0.95, beta5 = 0.5)' if faulty else 'no faults'}")
        print(head)
        for label, model, fl, crashed, t_end, vals in results:
            if fl != faulty:
                continue
            status = f"LOST at {t_end:.1f} s" if crashed else "airborne to 30 s"
            print(f"{label:20s} {model:6s} " + " ".join(f"{v:8.3f}" for v in vals) + f"  {status}")
        if faulty:
            for label, vals in PAPER_TABLE3.items():
                print(f"{label:20s} {'-':6s} " + " ".join(f"{v:8.3f}" for v in vals) + "  (Table 3)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
