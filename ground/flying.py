"""Fly a mission end to end: upload, arm, start, follow the progress until it is over.

Owns: the sequence MAVSDK users know (mission_raw upload, arm, start via
DO_SET_MODE AUTO.MISSION) and the rule for "over", watched on the vehicle's own
reports:
- a mission ending in NAV_LAND / NAV_RETURN_TO_LAUNCH is complete when the
  vehicle disarms after reaching its last items (the commander disarms on
  touchdown); a disarm earlier than that is a failure;
- any other mission is complete when MISSION_CURRENT says MISSION_STATE_COMPLETE,
  or when the last item was reached and the vehicle has left AUTO.MISSION;
- ``timeout_s`` wall seconds bound the whole flight.
Progress (item i of N, sim time, tracking error) goes to ``say`` once per second
and whenever the item changes; the vehicle's STATUSTEXTs are passed on.

Reusable by the scenario runner: ``fly(conn, items, ...) -> FlightResult``;
``on_start(t_s)`` is called once the vehicle reports AUTO.MISSION, with the sim
time at which it accepted the mode change (e.g. to schedule faults relative to the start).
Must not: print directly (``say`` is the caller's choice).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

from ground import action, mission
from ground.connection import Connection
from ground.telemetry import Tracker
from mqshared.mavlink_ids import mavlink

_LANDING_END = (mavlink.MAV_CMD_NAV_LAND, mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH)


@dataclass(frozen=True)
class FlightResult:
    completed: bool
    reason: str
    last_seq: int | None
    total: int
    wall_s: float
    start_sim_s: float | None = None     # sim time when the mission was seen started


def fly(conn: Connection, items, timeout_s: float = 600.0,
        say: Callable[[str], None] = lambda text: None,
        on_start: Callable[[float | None], None] | None = None) -> FlightResult:
    """Upload ``items``, arm, start the mission and follow it (see the module doc)."""
    tracker = Tracker()
    conn.add_listener(tracker.feed)
    try:
        started = time.monotonic()
        mission.upload(conn, items)
        say(f"uploaded {len(items)} items")
        action.arm(conn)
        say("armed")
        action.start_mission(conn)
        # When the vehicle accepted the mode change, not when a (1 Hz) HEARTBEAT confirmed it.
        start_sim_s = tracker.accepted_at_s.get(mavlink.MAV_CMD_DO_SET_MODE, tracker.sim_time_s)
        say("mission started" + (f" at sim t={start_sim_s:.3f} s" if start_sim_s is not None else ""))
        tracker.msgs.pop("MISSION_CURRENT", None)     # progress only from now on
        if on_start is not None:
            on_start(start_sim_s)
        return _follow(conn, tracker, items, started, start_sim_s, timeout_s, say)
    finally:
        conn.remove_listener(tracker.feed)


def _follow(conn, tracker: Tracker, items, started: float, start_sim_s: float | None,
            timeout_s: float, say) -> FlightResult:
    n = len(items)
    lands = items[-1].command in _LANDING_END
    deadline = started + timeout_s
    last_line, last_item, last_mode = 0.0, None, None

    def result(completed: bool, reason: str) -> FlightResult:
        prog = tracker.progress()
        return FlightResult(completed, reason, prog[0] if prog else None, n, time.monotonic() - started,
                            start_sim_s)

    while time.monotonic() < deadline:
        conn.pump(0.2)
        for text in tracker.take_texts():
            say(f"vehicle says: {text}")
        now = time.monotonic()
        prog = tracker.progress()
        item = prog[0] if prog else None
        mode = tracker.mode()
        if now - last_line >= 1.0 or item != last_item or (mode and mode[0]) != last_mode:
            say(tracker.progress_line())
            last_line, last_item, last_mode = now, item, mode and mode[0]
        reached_end = (n - 1) in tracker.reached or (item is not None and item >= n - 1)
        if mode is not None and not mode[1]:
            if lands and reached_end:
                return result(True, "landed and disarmed: mission complete")
            where = f"item {item + 1} of {n}" if item is not None else "an unknown item"
            return result(False, f"the vehicle disarmed at {where} before the mission was complete")
        if not lands and (tracker.mission_complete() or (
                (n - 1) in tracker.reached and mode is not None and mode[0] != "MISSION")):
            return result(True, "mission complete")
    where = f"item {last_item + 1} of {n}" if last_item is not None else "no progress report"
    return result(False, f"flight not over after {timeout_s:g} s ({where}, mode "
                         f"{last_mode or 'unknown'})")
