"""Benchmark (not a test): what HIL_STATE_QUATERNION's resolution does to the rotor commands.

The truth estimator of the SITL pair (``--estimator truth``) sees the plant through
HIL_STATE_QUATERNION: position as lat/lon degE7 and alt mm (about 1 cm), velocity as
int16 cm/s, attitude and rates as float32. In-process flights (tests/closed_loop.py)
see float64 truth. This flies the paper's Task 1 with its faults both ways, in one
process, AT2FBC, rigid plant, no noise: once on exact truth, once on truth that has
been through the real codec (the sim's Encoder.hil_state_quaternion, the autopilot's
split_hil + ground_truth + TruthEstimator), and compares the peripheral rotor commands'
mean change over 20 ms (SERVO_OUTPUT_RAW's period) on the healthy legs (6-14 s) and
the IAE over 0-30 s.

Why: the rotor plots (the paper's Fig. 15) of a truth-estimator scenario chatter while
the in-process flight does not; this shows that the 1 cm / 1 cm/s steps, through
k = 100 rate loops, are the cause, and that tracking is unaffected.
LAST line: ``chatter_ratio=<quantised / exact, mean over rotors 1-4>``.

    python bench/truth_resolution.py
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import closed_loop as cl  # noqa: E402  (tests/ is not a package)
from autopilot.allocation import Allocator  # noqa: E402
from autopilot.estimation.truth import TruthEstimator  # noqa: E402
from autopilot.link.hil import ground_truth, split_hil  # noqa: E402
from autopilot.topics import Wrench  # noqa: E402
from mqshared.airframe import load_airframe  # noqa: E402
from mqshared.geo import GeoOrigin  # noqa: E402
from mqshared.mavlink_ids import SIM_COMPONENT, SYSTEM_ID, mavlink  # noqa: E402
from sim.app import DEFAULT_CONFIG  # noqa: E402
from sim.config import load_sim_config  # noqa: E402
from sim.link.codec import Encoder  # noqa: E402


def through_the_link():
    """An estimate function: plant truth -> HIL_STATE_QUATERNION bytes -> TruthEstimator."""
    home = load_sim_config(DEFAULT_CONFIG).home
    origin = GeoOrigin(home.lat_deg, home.lon_deg, home.alt_m)
    enc = Encoder(mavlink.MAVLink(None, SYSTEM_ID, SIM_COMPONENT))
    est = TruthEstimator()

    def estimate(tr):
        lat, lon, alt = origin.to_geodetic(*tr.p_W_m)
        frame = enc.hil_state_quaternion(int(round(tr.time_s * 1e6)), tr, round(lat * 1e7), round(lon * 1e7),
                                         round(alt * 1000.0))
        (found,), _ = split_hil(frame)
        est.on_truth(ground_truth(found[1]))
        return est.estimate()
    return estimate


def main() -> int:
    alloc = Allocator(load_airframe(cl.NOMINAL_AIRFRAME))
    chatter = {}
    for label, estimate in (("exact truth (float64)", cl.estimate_from_truth),
                            ("through HIL_STATE_QUATERNION", through_the_link())):
        f = cl.fly("at2fbc", faults=cl.TASK1_FAULTS, estimate=estimate)
        w = np.array([alloc.allocate(Wrench(*u)).normalized for u in f.wrench])[(f.t > 6.0) & (f.t < 14.0), :4]
        step = 5                                             # 20 ms at 250 Hz
        chatter[label] = per_rotor = np.abs(w[step:] - w[:-step]).mean(axis=0)
        iae = f.iae()
        print(f"{label:30s} mean |dW| per 20 ms, rotors 1-4 (W_max units): "
              + " ".join(f"{v:.3f}" for v in per_rotor)
              + "; IAE " + " ".join(f"{a} {iae[a]:.3f}" for a in cl.AXES) + ("; CRASHED" if f.crashed else ""))
    exact, link = chatter.values()
    print(f"chatter_ratio={float(np.mean(link) / np.mean(exact)):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
