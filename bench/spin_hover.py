"""The relaxed-hover figures of the README (issue 11), measured in process on the rigid plant.

    .venv/bin/python bench/spin_hover.py [--figure docs/img/spin_task4.png]

Flies tests/spin_loop.py's loop (AT2FBC until the switch, then the spin controller; the
pattern is given, not estimated): rotors lost in hover on truth and on the EKF, a 2 m
step while spinning in either direction, and the estimate at 10, 15 and 20 rad/s.
Prints one line per flight; the window starts 5 s after the loss. --figure also draws the
EKF flight with rotors 1+3 lost: path, spin rate, rotor speeds, thrust axis against its setpoint.
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from autopilot.control.spin import SpinController, SpinGains  # noqa: E402
from autopilot.topics import Reference  # noqa: E402
from mqshared.strict_yaml import load_file  # noqa: E402
from spin_loop import SPIN_GAINS, SensorEstimator, fly_spin  # noqa: E402  (tests/ is not a package)

GAINS = load_file(SPIN_GAINS, SpinGains)


def summary(label, f, t0):
    w = f.window(t0)
    h = f.horizontal_error()[w].max()
    z = np.abs(f.p[w, 2] - f.ref_p[w, 2]).max()
    print(f"{label}: crashed {f.crashed}, spin {f.omega[-1, 2]:+.2f} rad/s, max horizontal error {h:.3f} m, "
          f"max altitude error {z:.3f} m, max tilt {f.tilt_deg[w].max():.2f} deg, "
          f"estimate: attitude <= {f.att_err_deg[w].max():.2f} deg, position <= {f.pos_err_m[w].max():.3f} m")


def step_ref(t):
    return Reference(round(t * 1e6), (0.0, 0.0, -3.0) if t < 8.0 else (2.0, 0.0, -3.0),
                     (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)


def figure(path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = fly_spin((1, 3), 10.0, 10.3, 30.0, sensors=SensorEstimator("ekf", 1))
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5))
    a = ax[0, 0]
    a.plot(f.p[:, 1] * 100.0, f.p[:, 0] * 100.0, lw=0.8)
    a.plot([0.0], [0.0], "k+", ms=12)
    a.set(xlabel="east, cm", ylabel="north, cm", title="path from 0 s (true position, EKF frame)")
    a.axis("equal")
    a = ax[0, 1]
    a.plot(f.t, f.omega[:, 2])
    a.set(xlabel="t, s", ylabel="r, rad/s", title="spin rate (rotors 1+3 lost at 10 s, switch at 10.3 s)")
    a = ax[1, 0]
    for i in range(6):
        a.plot(f.t, f.w[:, i], lw=0.8, label=f"W{i + 1}")
    a.set(xlabel="t, s", ylabel="rad/s", title="rotor speeds (truth)")
    a.legend(ncol=3, fontsize=8)
    a = ax[1, 1]
    w = f.t >= 20.0
    a.plot(f.t[w], f.axis_xy[w, 0], lw=0.8, label="z_B north")
    a.plot(f.t[w], f.axis_des_xy[w, 0], "--", lw=0.8, label="n_des north")
    a.plot(f.t[w], f.axis_xy[w, 1], lw=0.8, label="z_B east")
    a.plot(f.t[w], f.axis_des_xy[w, 1], "--", lw=0.8, label="n_des east")
    a.set(xlabel="t, s", ylabel="component", title="thrust axis against its setpoint (20-30 s)")
    a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    print(f"figure: {path}")


def linear_recovery() -> None:
    """An 11 degree tilt on the linear tilt model (motor lag in it) under the table's LQR design,
    the torque clipped at the pair's 0.39 N m, Euler steps of 0.1 ms: time back within 1.1 deg."""
    from mqshared.airframe import load_airframe
    from mqshared.relaxed_hover import spin_trim, tilt_model
    from sim.feasibility import lqr_gains
    af = load_airframe(ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
    w = GAINS.weights
    for r in (10.0, -10.0):
        a, b = tilt_model(af, r, spin_trim(af, (0.0, 1.0, 0.0, 1.0, 1.0, 1.0), r).h_z_kg_m2_s, "pitch")
        a, b = np.array(a), np.array(b)
        k = np.array(lqr_gains(af, r, "pitch", w.q_rate, w.q_axis, w.r_torque))
        x, dt, peak, last = np.array([0.0, 0.0, np.sin(np.radians(11.0)), 0.0, 0.0]), 1e-4, 0.0, 0.0
        for i in range(100_000):
            u = float(np.clip(-(k @ x), -0.39, 0.39))
            peak = max(peak, abs(u))
            x = x + dt * (a @ x + b * u)
            if np.degrees(np.arcsin(min(1.0, np.hypot(x[2], x[3])))) > 1.1:
                last = (i + 1) * dt
        print(f"linear model, spin {r:+g} rad/s: an 11 deg tilt within 1.1 deg after {last:.2f} s, "
              f"peak torque {peak:.3f} N m")


def main() -> None:
    if "--figure" in sys.argv:
        figure(sys.argv[sys.argv.index("--figure") + 1])
        return
    linear_recovery()
    for lost in ((1, 3), (2, 4), (1,)):
        name = "+".join(map(str, lost))
        summary(f"truth, rotor(s) {name} lost at 2 s", fly_spin(lost, 2.0, 2.3, 20.0), 7.0)
        summary(f"ekf seed 1, rotor(s) {name} lost at 10 s",
                fly_spin(lost, 10.0, 10.3, 30.0, sensors=SensorEstimator("ekf", 1)), 15.0)
    for rate in (15.0, 20.0):
        g = dataclasses.replace(GAINS, spin_rate_rad_s=rate)
        summary(f"ekf seed 2, rotors 1+3 lost, spin {rate:g} rad/s",
                fly_spin((1, 3), 10.0, 10.3, 30.0, gains=g, sensors=SensorEstimator("ekf", 2)), 15.0)
    orig = SpinController.__init__
    for sign in (1.0, -1.0):
        def init(self, *a, _s=sign, **k):
            orig(self, *a, **k)
            self.spin_rate_cmd_rad_s = _s * abs(self.spin_rate_cmd_rad_s)
        SpinController.__init__ = init
        f = fly_spin((1, 3), 2.0, 2.3, 25.0, reference=step_ref)
        he = f.horizontal_error()
        out = np.nonzero((he > 0.2) & (f.t >= 8.0))[0]
        settle = ("never (to the end)" if out.size and out[-1] == len(f.t) - 1
                  else f"after {f.t[out[-1]] - 8.0 if out.size else 0.0:.2f} s")
        print(f"truth, rotors 1+3 lost, 2 m step at 8 s, spin {sign * GAINS.spin_rate_rad_s:+g} rad/s: "
              f"within 0.2 m {settle}, max error from 2 s after the step {he[f.t >= 10.0].max():.3f} m")
    SpinController.__init__ = orig


if __name__ == "__main__":
    main()
