"""The effectiveness figure: the vehicle's estimate k_hat_i = MOTi_EFF against the truth 1 - beta_i.

Owns: effectiveness.png, one panel per rotor, time from the mission start; the
decisions (STATUSTEXT ``Motor <i> lost/degraded/healthy``) as marks on their
rotor's panel. Reads a FlightLog (ground/flightlog.py); writes only the file.
"""
from __future__ import annotations

import re
from pathlib import Path

from ground.flightlog import FlightLog
from ground.plot import _beta_steps, _pyplot, _save

_DECISION = re.compile(r"^Motor ([1-6]) (lost|degraded|healthy)")


def plot_effectiveness(log: FlightLog, t0_s: float, out_dir) -> Path:
    plt = _pyplot()
    out = Path(out_dir)
    t_end = float(log.eff_t_s[-1]) - t0_s if len(log.eff_t_s) else 1.0
    t_start = float(log.eff_t_s[0]) - t0_s if len(log.eff_t_s) else 0.0
    steps = _beta_steps([(t - t0_s, m, b) for t, m, b in log.losses], t_start, t_end)
    fig, axes = plt.subplots(6, 1, figsize=(8, 9), sharex=True)
    for i, ax in enumerate(axes):
        motor = i + 1
        ax.plot(log.eff_t_s - t0_s, log.eff[:, i], color=f"C{i}", label="estimate (MOT%d_EFF)" % motor)
        ts, bs = steps.get(motor, ([t_start, t_end], [0.0, 0.0]))
        ax.step(ts, [1.0 - b for b in bs], where="post", color="k", linestyle="--", linewidth=0.9,
                label="truth 1 - beta (sim)")
        for t, text in log.events:
            m = _DECISION.match(text)
            if m and int(m.group(1)) == motor:
                ax.axvline(t - t0_s, color="red" if m.group(2) == "lost" else "orange" if m.group(2) == "degraded"
                           else "green", linewidth=0.8, linestyle=":")
        ax.set_ylim(-0.05, 1.1)
        ax.set_ylabel(f"k{motor}")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="lower left", fontsize=7)
    axes[-1].set_xlabel("time since mission start, s (sim)")
    fig.suptitle("Rotor effectiveness: the vehicle's estimate against the sim's truth "
                 "(dotted: its decisions)", fontsize=10)
    path = out / "effectiveness.png"
    _save(plt, fig, path, [])
    return path
