"""The paper's figures from one or several flight logs (matplotlib, Agg backend, PNG files).

Owns: drawing, per log (several logs = several controllers, overlaid, the legend
naming each log):
- position.png  x, y and altitude (up, = -z NED) against the reference (Fig. 8a-c);
- attitude.png  phi, theta against zero and psi against the reference yaw (Fig. 7);
- path3d.png    the 3-D path with the reference (Fig. 8d);
- rotors.png    rotor commands W_i/W_max, motors 1..6, from SERVO_OUTPUT_RAW (Fig. 15);
- controls.png  U1..U4 from NAMED_VALUE_FLOAT, when a log has them (Fig. 9);
- faults.png    the fault timeline (Fig. 6): beta per motor from the sim's
                SIM_MOTn_LOSS PARAM_VALUEs or from ``faults`` given by the caller,
                with fault COMMAND_ACKs and STATUSTEXTs marked.
Time axis: sim seconds since each log's mission start (flightlog.py), so logs of
different runs line up; truth is the sim's ground truth in the vehicle's local NED.

matplotlib is imported only inside plot(), so the CLI runs without it.
Must not: compute the IAE (report.py does).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ground.errors import GroundError
from ground.flightlog import FlightLog, extract
from ground.tlog import read_tlog

_REF_STYLE = dict(color="black", linestyle="--", linewidth=1.0)


def _t0(log: FlightLog) -> float:
    if log.mission_start_s is not None:
        return log.mission_start_s
    return float(log.truth_t_s[0]) if len(log.truth_t_s) else 0.0


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise GroundError("matplotlib is not installed: install the plot extra "
                          "(pip install -e '.[plot]')") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(plt, fig, path: Path, written: list) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)


def _position(plt, logs, labels, out, written) -> None:
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    names = ("x (north), m", "y (east), m", "altitude (up), m")
    sign = (1.0, 1.0, -1.0)
    for k, ax in enumerate(axes):
        for log, label in zip(logs, labels):
            t0 = _t0(log)
            ax.plot(log.truth_t_s - t0, sign[k] * log.truth_p_W_m[:, k], label=label)
        ref = logs[0]
        ax.plot(ref.ref_t_s - _t0(ref), sign[k] * ref.ref_p_W_m[:, k], label="reference", **_REF_STYLE)
        ax.set_ylabel(names[k])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("time since mission start, s (sim)")
    fig.suptitle("Position tracking (paper Fig. 8a-c)")
    _save(plt, fig, out / "position.png", written)


def _attitude(plt, logs, labels, out, written) -> None:
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    names = ("roll phi, rad", "pitch theta, rad", "yaw psi, rad")
    for k, ax in enumerate(axes):
        for log, label in zip(logs, labels):
            ax.plot(log.truth_t_s - _t0(log), log.truth_euler_rad[:, k], label=label)
        ref = logs[0]
        t = ref.ref_t_s - _t0(ref)
        ax.plot(t, ref.ref_yaw_rad if k == 2 else np.zeros_like(t), label="reference", **_REF_STYLE)
        ax.set_ylabel(names[k])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("time since mission start, s (sim)")
    fig.suptitle("Attitude tracking (paper Fig. 7)")
    _save(plt, fig, out / "attitude.png", written)


def _path3d(plt, logs, labels, out, written) -> None:
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    for log, label in zip(logs, labels):
        p = log.truth_p_W_m
        ax.plot(p[:, 0], p[:, 1], -p[:, 2], label=label)
    r = logs[0].ref_p_W_m
    ax.plot(r[:, 0], r[:, 1], -r[:, 2], label="reference", **_REF_STYLE)
    ax.set_xlabel("x (north), m")
    ax.set_ylabel("y (east), m")
    ax.set_zlabel("altitude (up), m")
    ax.legend(loc="best", fontsize=8)
    ax.set_title("3-D path (paper Fig. 8d)")
    _save(plt, fig, out / "path3d.png", written)


def _rotors(plt, logs, labels, out, written) -> None:
    fig, axes = plt.subplots(3, 2, figsize=(9, 8), sharex=True, sharey=True)
    for i, ax in enumerate(axes.flat):
        for log, label in zip(logs, labels):
            ax.plot(log.rotor_t_s - _t0(log), log.rotor_norm[:, i], label=label, linewidth=0.9)
        ax.set_title(f"motor {i + 1}" + (" (coaxial)" if i >= 4 else ""), fontsize=9)
        ax.set_ylim(-0.05, 1.05)
        ax.grid(True, alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel("W / W_max")
    for ax in axes[-1]:
        ax.set_xlabel("time since mission start, s (sim)")
    axes[0, 0].legend(loc="best", fontsize=8)
    fig.suptitle("Rotor speed commands from SERVO_OUTPUT_RAW (paper Fig. 15)")
    _save(plt, fig, out / "rotors.png", written)


def _controls(plt, logs, labels, out, written) -> None:
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    names = ("U1 thrust, N", "U2 roll torque, N m", "U3 pitch torque, N m", "U4 yaw torque, N m")
    for k, ax in enumerate(axes):
        for log, label in zip(logs, labels):
            if len(log.u_t_s):
                ax.plot(log.u_t_s - _t0(log), log.u[:, k], label=label, linewidth=0.9)
        ax.set_ylabel(names[k])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("time since mission start, s (sim)")
    fig.suptitle("Virtual controls U1..U4 (paper Fig. 9)")
    _save(plt, fig, out / "controls.png", written)


def _beta_steps(changes, t_start: float, t_end: float) -> dict[int, tuple[list, list]]:
    """Per motor, step-plot points from (t_s, motor, beta) changes (beta 0 before the first)."""
    steps: dict[int, tuple[list, list]] = {}
    for t, motor, beta in sorted(changes):
        ts, bs = steps.setdefault(motor, ([], []))
        if not ts:
            ts.append(min(t_start, t))
            bs.append(0.0)
        ts.append(t)
        bs.append(beta)
    for ts, bs in steps.values():
        ts.append(max(t_end, ts[-1]))
        bs.append(bs[-1])
    return steps


def _faults(plt, log: FlightLog, faults, out, written) -> None:
    t0 = _t0(log)
    span = ((float(log.truth_t_s[0]) - t0, float(log.truth_t_s[-1]) - t0) if len(log.truth_t_s)
            else (0.0, 1.0))
    changes = [(t - t0, m, b) for t, m, b in (faults if faults is not None else log.losses)]
    source = "given by the caller" if faults is not None else "SIM_MOTn_LOSS from the sim"
    steps = _beta_steps(changes, span[0], span[1])
    # One panel per faulted motor, as the paper's Fig. 6 (equal betas would hide each other).
    fig, axes = plt.subplots(max(len(steps), 1), 1, figsize=(8, 1.2 + 1.6 * max(len(steps), 1)),
                             sharex=True, squeeze=False)
    axes = axes[:, 0]
    events = [(t - t0, text) for t, text in log.events
              if "INJECT_FAILURE" in text or "fault" in text.lower() or "motor" in text.lower()]
    for ax, (motor, (ts, bs)) in zip(axes, sorted(steps.items())):
        ax.step(ts, bs, where="post", color=f"C{motor - 1}")
        ax.set_ylabel(f"beta{motor}")
        ax.set_ylim(-0.05, 1.05)
    if not steps:
        axes[0].text(0.5, 0.5, "no fault recorded", transform=axes[0].transAxes, ha="center")
    for ax in axes:
        for t, _ in events:
            ax.axvline(t, color="grey", linewidth=0.6, linestyle=":")
        ax.grid(True, alpha=0.3)
        ax.set_xlim(span[0], max(span[1], span[0] + 1.0))
    # One label per instant (the sim reports each motor's change on its own line).
    grouped: dict[float, list[str]] = {}
    for t, text in events:
        grouped.setdefault(round(t, 2), []).append(text)
    for t, texts in grouped.items():
        label = texts[0][:40] + (f" (+{len(texts) - 1} more)" if len(texts) > 1 else "")
        axes[0].annotate(label, (t, 0.5), xytext=(4, 0), textcoords="offset points", fontsize=7,
                         va="center", color="grey")
    axes[-1].set_xlabel("time since mission start, s (sim)")
    fig.suptitle(f"Actuator faults, loss of effectiveness beta (paper Fig. 6), {source}", fontsize=10)
    _save(plt, fig, out / "faults.png", written)


def default_labels(paths: list[Path]) -> list[str]:
    """Legend names: the file stems, or with their folder where stems repeat
    (mq-scenario table writes <scenario>/<controller>/flight.tlog), else the paths."""
    for name in (lambda p: p.stem, lambda p: f"{p.parent.name}/{p.stem}", str):
        labels = [name(p) for p in paths]
        if len(set(labels)) == len(labels):
            return labels
    return labels


def plot(tlogs, out_dir, labels=None, faults=None) -> list[Path]:
    """Draw the figure set from ``tlogs`` into ``out_dir``; return the files written.

    ``labels`` name the logs in legends (default: default_labels). ``faults`` is an
    optional iterable of (t_s sim time, motor 1..6, beta) for the fault timeline of
    the first log, used instead of its recorded SIM_MOTn_LOSS values.
    """
    paths = [Path(p) for p in tlogs]
    if not paths:
        raise ValueError("plot: no log given")
    labels = list(labels) if labels is not None else default_labels(paths)
    if len(labels) != len(paths):
        raise ValueError(f"plot: {len(labels)} labels for {len(paths)} logs")
    return plot_logs([extract(read_tlog(p)) for p in paths], [str(p) for p in paths], out_dir, labels, faults)


def plot_logs(logs, names, out_dir, labels, faults=None) -> list[Path]:
    """plot() for logs already extracted (a caller that has read them saves a second read);
    ``names`` say which log an error is about."""
    for name, log in zip(names, logs):
        if len(log.truth_t_s) == 0 or len(log.ref_t_s) == 0:
            raise ValueError(f"{name}: the log needs the sim's HIL_STATE_QUATERNION and the "
                             f"vehicle's POSITION_TARGET_LOCAL_NED to draw tracking figures")
    plt = _pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    _position(plt, logs, labels, out, written)
    _attitude(plt, logs, labels, out, written)
    _path3d(plt, logs, labels, out, written)
    if any(len(log.rotor_t_s) for log in logs):
        _rotors(plt, logs, labels, out, written)
    if any(len(log.u_t_s) for log in logs):
        _controls(plt, logs, labels, out, written)
    _faults(plt, logs[0], faults, out, written)
    return written
