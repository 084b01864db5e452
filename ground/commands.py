"""The mq-gcs subcommands: each turns parsed arguments into capability calls and prints the result.

Owns: the order of operations of every subcommand and what it prints (stdout for
results, stderr only through the CLI's error mapping). Input that can be checked
offline (mission files, motor numbers, loss values) is checked BEFORE connecting,
so a typo never waits for a vehicle. Online commands get a Connection that sends
the GCS heartbeat and has seen the vehicle's HEARTBEAT.

Must not: parse arguments (cli.py) or speak the protocols itself.
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

from ground import action, failure, flying, mission, param
from ground.connection import Connection
from ground.errors import GroundError
from ground.missions_format import format_wpl, load_mission, localize_to_global, save_wpl
from ground.telemetry import Tracker
from ground.tlog import TlogWriter
from mqshared.geo import GeoOrigin
from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SIM_COMPONENT, SYSTEM_ID, mavlink
from mqshared.names import motor_loss_param

_PREPARE = {}


def _prepares(prepare):
    """Register ``prepare(args)`` to run (offline checks) before ``func`` connects."""
    def wrap(func):
        _PREPARE[func] = prepare
        return func
    return wrap


def with_connection(args) -> int:
    prepare = _PREPARE.get(args.func)
    if prepare is not None:
        prepare(args)
    tlog = TlogWriter(args.tlog) if args.tlog else None
    try:
        with Connection(args.connect, tlog=tlog) as conn:
            conn.start_heartbeat()
            conn.wait_heartbeat(args.connect_timeout)
            return args.func(args, conn)
    finally:
        if tlog is not None:
            tlog.close()


# ---- status ------------------------------------------------------------------------------

def _request_losses(conn: Connection) -> None:
    for m in failure.MOTORS:
        conn.send(mavlink.MAVLink_param_request_read_message(SYSTEM_ID, SIM_COMPONENT,
                                                             motor_loss_param(m).encode(), -1))


def status(args, conn: Connection) -> int:
    tracker = Tracker()
    conn.add_listener(tracker.feed)
    _request_losses(conn)
    conn.pump(1.2)
    try:
        while True:
            print("\n".join(tracker.status_lines()), flush=True)
            for text in tracker.take_texts():
                print(f"vehicle says: {text}")
            if args.once:
                return 0
            print("-" * 40, flush=True)
            _request_losses(conn)
            conn.pump(1.0)
    except KeyboardInterrupt:          # Ctrl-C is how a live status ends
        return 0


# ---- actions -----------------------------------------------------------------------------

def arm(args, conn):
    action.arm(conn)
    print("armed")
    return 0


def disarm(args, conn):
    action.disarm(conn, force=args.force)
    print("disarmed")
    return 0


def takeoff(args, conn):
    action.takeoff(conn, args.alt_m)
    print(f"taking off to {args.alt_m:g} m")
    return 0


def land(args, conn):
    action.land(conn)
    print("landing")
    return 0


def rtl(args, conn):
    action.rtl(conn)
    print("returning to launch")
    return 0


def mode(args, conn):
    action.set_mode(conn, args.name)
    print(f"mode {args.name.upper()}")
    return 0


# ---- missions ----------------------------------------------------------------------------

def _load_items(args) -> None:
    args.items = load_mission(args.file)
    if not args.items:
        raise ValueError(f"{args.file}: the mission has no items")


@_prepares(_load_items)
def mission_upload(args, conn):
    mission.upload(conn, args.items)
    print(f"uploaded {len(args.items)} items from {args.file}")
    return 0


def _home(conn: Connection) -> tuple[float, float, float] | None:
    home = conn.latest("HOME_POSITION")
    if home is None:
        try:
            home = conn.wait_for("HOME_POSITION", timeout_s=1.5, what="HOME_POSITION")
        except GroundError:
            return None
    return home.latitude * 1e-7, home.longitude * 1e-7, home.altitude * 1e-3


def mission_download(args, conn):
    items = mission.download(conn)
    home = _home(conn)
    if args.file:
        save_wpl(args.file, items, home)
        print(f"downloaded {len(items)} items to {args.file}"
              + ("" if home else " (the vehicle sent no HOME_POSITION: no home line)"))
    else:
        print(format_wpl(items, home), end="")
    return 0


def mission_clear(args, conn):
    mission.clear(conn)
    print("mission cleared")
    return 0


def mission_start(args, conn):
    action.start_mission(conn)
    print("mission started")
    return 0


def mission_convert(args) -> int:
    items = load_mission(args.file)
    home = None
    if args.home is not None:
        if len(args.home) != 3 or not all(math.isfinite(v) for v in args.home):
            raise ValueError("--home: expected LAT,LON,ALT (degrees, degrees, metres MSL)")
        home = args.home
        items = localize_to_global(items, GeoOrigin(*home))
    save_wpl(args.out, items, home)
    print(f"wrote {len(items)} items to {args.out}")
    return 0


@_prepares(_load_items)
def fly(args, conn):
    result = flying.fly(conn, args.items, args.timeout, say=lambda text: print(text, flush=True))
    if not result.completed:
        raise GroundError(result.reason)
    print(f"{result.reason} ({result.wall_s:.1f} s wall)")
    return 0


# ---- faults ------------------------------------------------------------------------------

def _check_fault(args) -> None:
    failure.check_motor(args.motor)
    beta = 1.0 if args.off else failure.check_beta(args.loss)
    if args.at is not None and not (math.isfinite(args.at) and args.at >= 0.0):
        raise ValueError(f"--at {args.at}: expected sim seconds >= 0")
    args.beta = beta


@_prepares(_check_fault)
def fault_inject(args, conn):
    if args.at is not None:
        failure.schedule(conn, args.motor, args.beta, args.at)
        print(f"motor {args.motor}: loss {args.beta:g} scheduled at sim t = {args.at:g} s")
    elif args.off:
        failure.motor_off(conn, args.motor)
        print(f"motor {args.motor}: off (loss 1)")
    else:
        failure.set_loss(conn, args.motor, args.beta)
        print(f"motor {args.motor}: loss {args.beta:g}")
    return 0


@_prepares(lambda args: args.motor is None or failure.check_motor(args.motor))
def fault_clear(args, conn):
    failure.clear(conn, args.motor)
    print("all motors healthy" if args.motor is None else f"motor {args.motor} healthy")
    return 0


# ---- parameters --------------------------------------------------------------------------

_NAMES = {AUTOPILOT_COMPONENT: "vehicle", SIM_COMPONENT: "sim"}


def params_list(args, conn):
    values = param.list_params(conn, param.COMPONENTS[args.component])
    for pv in values:
        print(f"{_NAMES.get(pv.component, pv.component):<8} {pv.name:<16} {pv.text()}")
    return 0


def params_get(args, conn):
    pv = param.get_param(conn, args.name)
    print(f"{_NAMES.get(pv.component, pv.component):<8} {pv.name:<16} {pv.text()}")
    return 0


def params_set(args, conn):
    pv = param.set_param(conn, args.name, args.value)
    print(f"{_NAMES.get(pv.component, pv.component):<8} {pv.name:<16} {pv.text()}")
    return 0


# ---- logs, reports, figures --------------------------------------------------------------

def _check_log(args) -> None:
    if args.duration is not None and not (args.duration > 0):
        raise ValueError(f"--duration {args.duration}: expected seconds > 0")


@_prepares(_check_log)
def log(args, conn):
    with TlogWriter(args.file) as writer:
        conn.add_listener(lambda msg: writer.write(msg.get_msgbuf()))
        print(f"recording to {args.file}" + (f" for {args.duration:g} s" if args.duration else
                                             " (Ctrl-C to stop)"), flush=True)
        deadline = None if args.duration is None else time.monotonic() + args.duration
        try:
            while deadline is None or time.monotonic() < deadline:
                conn.recv(0.5 if deadline is None else max(0.0, min(0.5, deadline - time.monotonic())))
        except KeyboardInterrupt:
            pass
        print(f"recorded {writer.count} messages to {args.file}")
    return 0


def report(args) -> int:
    from ground.flightlog import extract
    from ground.report import iae_from_log, markdown_table, parse_window
    from ground.tlog import read_tlog
    log = extract(read_tlog(args.file))
    t0, duration = args.t0, args.duration
    if args.window is not None:
        if t0 is not None or duration is not None:
            raise ValueError("--window replaces --t0 and --duration: give one or the other")
        a, b = parse_window(args.window)
        if log.mission_start_s is None:
            raise ValueError(f"{args.file}: no mission start in the log: give --t0 and --duration")
        t0, duration = log.mission_start_s + a, b - a
    result = iae_from_log(log, t0, duration)
    print(json.dumps(result, indent=2) if args.json else markdown_table(result, title=str(args.file)))
    return 0


def plot(args) -> int:
    from ground.plot import plot as draw
    labels = args.labels.split(",") if args.labels else None
    paths = draw([Path(f) for f in args.files], Path(args.out), labels=labels)
    for p in paths:
        print(p)
    return 0
