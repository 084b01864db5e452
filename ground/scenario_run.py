"""Fly one scenario: start the pair, upload, record, stop, report (mq-scenario run).

Owns the run, in this order (every wait bounded, every child stopped):
1. the ground's loopback port, bound on port 0 (any free one); every other port is
   also bound on 0 by its owner and learnt (the sim prints its HIL port, the
   vehicle's ground port is its telemetry's source), so runs side by side never clash;
2. the sim, with the scenario's faults and plant changes as its schedule on
   absolute sim time, seed, noise, model, initial yaw and --duration, held
   (--start-on-stdin) once bound;
3. the autopilot, told to arm and start its mission at the exact sim time
   ``start_at_s`` (--autostart-at), so the flight never depends on how fast this
   process or the machine is (with ``transport="inprocess"`` one program,
   python -m mqharness.run, is both 2 and 3, with no HIL socket); the sim waits until
4. the mission upload over MAVLink is done: nothing flies before it;
5. recording every datagram the vehicle sends into DIR/flight.tlog (raw, no
   parsing on the hot path) until the sim has written its summary (it has flown
   the run), then stopping the autopilot, still recording until it has exited;
6. the report: IAE and max error per axis over [start, start + duration_s]
   (ground/report.py), crash (the sim's summary), mission completion (the last
   item reached), the achieved real-time factor, the expectations, figures.
Faults therefore land on exact sim time whatever the lockstep speed, and the same
scenario and seed give the same flight sample for sample.
"""
from __future__ import annotations

import dataclasses
import json
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ground.connection import Connection
from ground.errors import GroundError, Timeout
from ground.fdi_report import fdi_block, judge_fdi
from ground.flightlog import REPORT_MESSAGES, extract
from ground.mission import upload
from ground.report import iae_from_log
from ground.scenario import Scenario, judge, judge_estimate, sim_schedule_yaml, sim_wind_args
from ground.tlog import TlogWriter, read_tlog
from mqshared.mavlink_ids import LOOPBACK

_STARTED = re.compile(r"Autostart: mission started at t = ([0-9.]+) s")
_STOP_WAIT_S = 3.0
_BOUND = re.compile(r"sim: HIL port bound at [^ ]+:([0-9]+),")
_BIND_WAIT_S = 15.0
_CONTROL_PERIOD_S = 0.004       # the autopilot's default control period (250 Hz)
# The truth and the reference are streamed every 20 ms of sim time: a log may end up to one
# period (and the last stamp's rounding) short of the window without anything being lost.
_COVERAGE_SLACK_S = 0.025


@dataclass(frozen=True)
class RunOptions:
    out_dir: Path
    controller: str | None = None       # overrides the scenario's
    estimator: str | None = None
    speedup: float = 0.0                # 0 = flat out
    seed: int | None = None
    figures: bool = True
    wall_limit_s: float = 300.0         # a run that takes longer than this is abandoned
    transport: str = "udp"              # TRANSPORTS: two programs over UDP, or one (mqharness)
    gcs_listen_port: int | None = None  # the vehicle's port for more ground peers (None: any free one)
    windows: tuple[tuple[float, float], ...] = ()   # extra IAE windows, s after the mission start
    # inprocess only: starts the harness for (its options, DIR) and returns it as a _Child-like
    # object; None: a fresh python -m mqharness.run (campaigns pass a long-lived worker's).
    harness: Callable | None = None


# udp: the sim and the autopilot as two programs over the HIL link; inprocess: both in
# one program (python -m mqharness.run), the same bytes without the HIL socket.
TRANSPORTS = ("udp", "inprocess")


class _Child:
    """A program of the pair, its output kept in DIR/<name>.log."""

    def __init__(self, name: str, argv: list[str], out_dir: Path, start_line: bool = False):
        self.name = name
        self.log_path = out_dir / f"{name}.log"
        self._log = open(self.log_path, "w")
        self.proc = subprocess.Popen(argv, stdout=self._log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.PIPE if start_line else subprocess.DEVNULL)

    def release(self) -> None:
        """Send the start line a ``--start-on-stdin`` program waits for."""
        try:
            self.proc.stdin.write(b"start\n")
            self.proc.stdin.close()
        except OSError:                 # it died meanwhile: the run loop reports its log
            pass

    def request_stop(self) -> None:
        """SIGINT, which both programs take as "stop" (they finish what they send first)."""
        if self.proc.poll() is None:
            self.proc.send_signal(subprocess.signal.SIGINT)

    def stop(self, ask: bool = True) -> None:
        """Stop it (``ask``: SIGINT first; else it is ending by itself) and wait, bounded."""
        if self.proc.poll() is None:
            if ask:
                self.request_stop()
            try:
                self.proc.wait(_STOP_WAIT_S)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(_STOP_WAIT_S)
        self._log.close()

    def text(self) -> str:
        return self.log_path.read_text(errors="replace")


def run_scenario(scn: Scenario, items, opts: RunOptions) -> dict:
    """Fly ``scn`` and return its report (also written to DIR/report.json)."""
    wall0 = time.monotonic()
    out = Path(opts.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    controller = opts.controller or scn.controller
    estimator = opts.estimator or scn.estimator
    seed = scn.seed if opts.seed is None else opts.seed
    if opts.transport not in TRANSPORTS:
        raise ValueError(f"transport {opts.transport!r}: expected one of {', '.join(TRANSPORTS)}")
    faults_path = out / "faults.yaml"
    faults_path.write_text(sim_schedule_yaml(scn))
    summary_path = out / "sim_summary.json"
    summary_path.unlink(missing_ok=True)         # a stale one from an earlier run in DIR is no summary
    py = sys.executable
    tlog_path = out / "flight.tlog"
    tlog = TlogWriter(tlog_path)
    sim_args = ["--speedup", repr(opts.speedup), "--seed", str(seed), "--noise", "on" if scn.noise else "off",
                "--model", scn.model, "--fault-model", scn.fault_model, "--faults", str(faults_path),
                "--init-yaw", repr(scn.initial_yaw_rad),
                "--duration", repr(scn.start_at_s + scn.flight_s), "--summary", str(summary_path),
                "--start-on-stdin", *sim_wind_args(scn)]
    ap = sim = conn = None
    try:
        # Every port is bound by its owner on port 0 and learnt, never picked and hoped free,
        # so runs side by side never clash: the ground's first (it is --gcs), the vehicle's
        # ground port is learnt from its telemetry, the sim's HIL port from its output.
        conn = Connection(f"udpin:{LOOPBACK}:0", tlog=tlog)
        vehicle_args = ["--gcs", f"{LOOPBACK}:{conn.local_port}",
                        "--gcs-listen", f"{LOOPBACK}:{opts.gcs_listen_port or 0}",
                        "--controller", controller, "--estimator", estimator, "--autostart-at",
                        repr(scn.start_at_s)]
        vehicle_args += ["--gains", scn.gains] if scn.gains else []
        vehicle_args += ["--airframe", scn.nominal_airframe] if scn.nominal_airframe else []
        vehicle_args += ["--ftc"] if scn.ftc else []
        if opts.transport == "inprocess":
            # One program hosts both; it holds the flight until the start line, serving the upload.
            ap = sim = (opts.harness or _fresh_harness)([*vehicle_args, "--sim", *sim_args], out)
        else:
            # The sim loads (imports, configs, plant) and binds, then waits for the start line
            # while the vehicle starts and takes the mission: nothing flies before the upload.
            sim = _Child("sim", [py, "-m", "sim", "--hil", f"{LOOPBACK}:0", *sim_args], out, start_line=True)
            hil = _bound_hil_port(scn, sim)
            ap = _Child("autopilot", [py, "-m", "autopilot", "--hil", f"{LOOPBACK}:{hil}", *vehicle_args], out)
        conn.start_heartbeat()
        _await_vehicle(scn, conn, ap)
        upload(conn, items)
        sim.release()
        deadline = time.monotonic() + opts.wall_limit_s
        while sim.proc.poll() is None and not summary_path.exists():
            if time.monotonic() > deadline:
                raise GroundError(f"scenario {scn.name}: the sim did not finish {scn.start_at_s + scn.flight_s:g} s "
                                  f"of sim time within {opts.wall_limit_s:g} s wall")
            if ap is not sim and ap.proc.poll() is not None:
                _child_failed(scn, ap)
            conn.record_raw(0.02)
        # The sim has flown its run (its summary is written before it exits): the vehicle
        # stops now, while the sim exits, instead of after it; its last frames are recorded.
        if ap is not sim:                       # the harness ends by itself after its summary
            ap.request_stop()
        ap_deadline = time.monotonic() + _STOP_WAIT_S
        while ap.proc.poll() is None and time.monotonic() < ap_deadline:
            conn.record_raw(0.02)
        conn.record_raw(0.0)
        sim.stop(ask=False)                     # it has flown its run and is exiting
    finally:
        if sim is not None and sim is not ap:
            sim.stop()
        if ap is not None:
            ap.stop()
        if conn is not None:
            conn.close()
        tlog.close()
    summary = _sim_summary(scn, sim, out)
    flight_wall_s = time.monotonic() - wall0
    return _report(scn, items, controller, estimator, seed, out, summary, wall0, flight_wall_s, opts)


def _fresh_harness(argv: list[str], out: Path) -> _Child:
    return _Child("harness", [sys.executable, "-m", "mqharness.run", *argv], out, start_line=True)


def _bound_hil_port(scn: Scenario, sim: "_Child") -> int:
    """The HIL port the sim bound (it prints it before waiting for the start line)."""
    deadline = time.monotonic() + _BIND_WAIT_S
    while time.monotonic() < deadline:
        if (m := _BOUND.search(sim.text())):
            return int(m.group(1))
        if sim.proc.poll() is not None:
            _child_failed(scn, sim)
        time.sleep(0.01)
    raise GroundError(f"scenario {scn.name}: the sim did not bind its HIL port within {_BIND_WAIT_S:g} s "
                      f"(see {sim.log_path})")


def _await_vehicle(scn: Scenario, conn: Connection, ap: "_Child", timeout_s: float = 15.0) -> None:
    """The vehicle's first HEARTBEAT; a vehicle program that exits meanwhile (a bad gains file,
    say) is reported with its own last line at once, not as a silent vehicle after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            conn.wait_heartbeat(timeout_s=min(0.25, max(deadline - time.monotonic(), 0.0)))
            return
        except Timeout:
            if ap.proc.poll() is not None:
                _child_failed(scn, ap)
            if time.monotonic() >= deadline:
                raise Timeout(f"no HEARTBEAT from the vehicle within {timeout_s:g} s "
                              f"(see {ap.log_path})") from None


def _child_failed(scn: Scenario, child: "_Child"):
    """Raise for a program of the pair that stopped on its own: exit 2 is a bad input."""
    lines = [line for line in child.text().splitlines() if line.strip()]
    last = lines[-1] if lines else "(no output)"
    error = ValueError if child.proc.returncode == 2 else GroundError
    raise error(f"scenario {scn.name}: the {child.name} exited with code {child.proc.returncode}: {last}")


def _sim_summary(scn: Scenario, sim: "_Child", out: Path) -> dict:
    """The sim's own account of the run; a sim that did not fly the whole run fails the run."""
    if sim.proc.returncode not in (0, 1):           # 1: it ran to the end and the plant crashed
        _child_failed(scn, sim)
    try:
        summary = json.loads((out / "sim_summary.json").read_text())
    except (OSError, ValueError):
        raise GroundError(f"scenario {scn.name}: the sim wrote no summary (see {sim.log_path})") from None
    end_s = scn.start_at_s + scn.flight_s
    if summary["time_s"] < end_s - 1e-6:
        raise GroundError(f"scenario {scn.name}: the sim stopped at t = {summary['time_s']:.3f} s, before "
                          f"{end_s:g} s (see {sim.log_path})")
    return summary


def _windows(log, t0: float, windows) -> list[dict]:
    """IAE, max error and the tilt bound over each (start, end) window, s after the mission start."""
    out = []
    for a, b in windows:
        r = iae_from_log(log, t0 + a, b - a)
        out.append({"window": [a, b], "iae": r["iae"], "max_abs_error": r["max_abs_error"],
                    "tilt_iae_bound": r["tilt_iae_bound"]})
    return out


def _mission_start_s(scn: Scenario, log) -> float:
    """When the vehicle says it started the mission (its STATUSTEXT, on sim time). Faults were
    scheduled for start_at_s: a later start would misplace them, so it fails the run."""
    starts = [float(m.group(1)) for _, text in log.events if (m := _STARTED.search(text))]
    if not starts:
        raise GroundError(f"scenario {scn.name}: the mission never started (see autopilot.log)")
    if abs(starts[0] - scn.start_at_s) > _CONTROL_PERIOD_S + 1e-6:
        raise GroundError(f"scenario {scn.name}: the mission started at t = {starts[0]:.3f} s, not at "
                          f"start_at_s = {scn.start_at_s:g} s, so the faults would be misplaced "
                          "(is the estimator ready by then?)")
    return starts[0]


def _report(scn: Scenario, items, controller, estimator, seed, out: Path, summary: dict,
            wall0: float, flight_wall_s: float, opts: RunOptions) -> dict:
    # The figures need every series; the report alone only truth, reference and events.
    log = extract(read_tlog(out / "flight.tlog", None if opts.figures else REPORT_MESSAGES))
    t0 = _mission_start_s(scn, log)
    result = iae_from_log(log, t0, scn.duration_s)
    if result["duration_s"] < scn.duration_s - _COVERAGE_SLACK_S:
        raise GroundError(f"scenario {scn.name}: the log covers only {result['duration_s']:.3f} s of the "
                          f"{scn.duration_s:g} s window (recording lost data?)")
    reached = {seq for _, seq in log.items_reached}
    completed = len(items) > 0 and (len(items) - 1) in reached
    crashed = bool(summary["crashed"])
    exp = scn.expectations
    late = (result if exp.max_error_from_s is None
            else iae_from_log(log, t0 + exp.max_error_from_s, scn.duration_s - exp.max_error_from_s))
    checks = judge(exp, result["iae"], late["max_abs_error"], crashed, completed, late["max_horizontal_error_m"])
    if exp.landed_and_disarmed:
        disarmed = any(text.startswith("Disarmed: landed") for _, text in log.events)
        checks.append({"name": "landed_and_disarmed", "limit": True, "value": disarmed, "passed": disarmed})
    fdi = fdi_block(log, t0)
    checks += judge_fdi(fdi, scn.expectations.fdi_max_delay_s, scn.expectations.fdi_max_error)
    checks += judge_estimate(scn.expectations, result["estimate_error_iae"])
    report = {
        "scenario": scn.name, "description": scn.description, "source": scn.source,
        "controller": controller, "gains": scn.gains, "estimator": estimator, "model": scn.model,
        "fault_model": scn.fault_model, "nominal_airframe": scn.nominal_airframe, "seed": seed,
        "noise": scn.noise, "duration_s": scn.duration_s, "mission_start_s": t0,
        "window_s": [result["t0_s"], result["t0_s"] + result["duration_s"]],
        "iae": result["iae"], "max_abs_error": result["max_abs_error"], "units": result["units"],
        "max_horizontal_error_m": result["max_horizontal_error_m"],
        "tilt_iae_bound": result["tilt_iae_bound"], "windows": _windows(log, t0, opts.windows),
        "estimate_error_iae": result["estimate_error_iae"],
        "crashed": crashed, "crash_reason": summary["crash_reason"],
        "completed": completed, "items_reached": sorted(reached), "items": len(items),
        "rtf": round(summary["real_time_factor"], 2),
        "flight_wall_s": round(flight_wall_s, 3),
        "faults": [{"t_s": f.t_s, "motor": f.motor, "loss": f.loss} for f in scn.faults],
        "plant_changes": [{"t_s": c.t_s, "mass_scale": c.mass_scale, "inertia_scale": c.inertia_scale}
                          for c in scn.plant_changes],
        "wind": None if scn.wind is None else dataclasses.asdict(scn.wind),
        "ftc": scn.ftc, "fdi": fdi,
        "recording_lost_frames": log.lost_frames,
        "notes": result["notes"], "expectations": checks,
        "passed": all(c["passed"] for c in checks),
    }
    if opts.figures:
        from ground.plot import plot_logs
        faults = [(t0 + f.t_s, f.motor, f.loss) for f in scn.faults]
        report["figures"] = [str(p) for p in plot_logs([log], [str(out / "flight.tlog")], out, [controller],
                                                       faults)]
        if len(log.eff_t_s):
            from ground.fdi_plot import plot_effectiveness
            report["figures"].append(str(plot_effectiveness(log, t0, out)))
    report["wall_s"] = round(time.monotonic() - wall0, 3)
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    return report
