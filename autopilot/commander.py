"""The commander: arming, flight modes, failsafes and landed detection (pure).

Owns: the vehicle's armed state, FlightMode, LandedState and mission progress,
and which navigator plan (autopilot/navigation) makes the reference. Local NED
around home, SI units. Time comes in as arguments: sim seconds ``t_s`` for all
flight logic, wall seconds ``now_wall_s`` ONLY for the GCS-loss failsafe (a
person is on the other side). Nothing is sent from here: commands return a
Result, and update() returns the reference plus Events; the wiring turns them
into COMMAND_ACK (MAV_RESULT_<outcome.name>), STATUSTEXT (MAV_SEVERITY_<name>),
MISSION_ITEM_REACHED, MISSION_CURRENT (MISSION_STATE_<name>) and
EXTENDED_SYS_STATE (MAV_LANDED_STATE_<name>).

API (the wiring calls; commands act on the state of the last update()):
  c = Commander(params: FlightParams, origin: GeoOrigin | None, hover_thrust_n: float)
  c.set_origin(origin)   # once the estimator knows it; until then missions are checked
                         # against a provisional origin
  c.update(t_s, estimate, thrust_n, now_wall_s) -> CommanderOutput
  c.set_hil_connected(connected) ; c.gcs_message(now_wall_s) ; c.set_params(params)
  c.arm(force=False) c.disarm(force=False) c.set_mode(mode) c.takeoff(alt_m=None)
  c.land() c.rtl() c.mission_start(first_seq=None, last_seq=None)
  c.set_mission_current(seq) c.change_speed(speed_type, speed_m_s) c.set_mission(items)
  c.check_mission(items)  (dry run)   c.note(text, severity)  (a line for the events)
  -> Result(outcome, reason, code); a refused command changes nothing.

Modes (rows of mqshared/flight_modes.py: plan, arming and entry rules; disarmed: any
selectable mode may be chosen, nothing flies; every disarm -> HOLD):
  mode     on the ground, armed              in the air
  HOLD     rotors idle (output.idle)         hold where HOLD began, v = 0
  TAKEOFF  climb at this xy to the altitude (NAV_TAKEOFF's or MIS_TAKEOFF_ALT), hold
  MISSION  fly the mission from the current item (from the first once complete);
           at the end hold the last point, or land if it ends with LAND/RTL
  LAND     idle, disarm after COM_DISARM_LAND   descend at MPC_LAND_SPEED, disarm on touchdown
  RTL      refused                           climb to RTL_RETURN_ALT, fly home, land
Composed of pure parts: arming and mode-entry checks (autopilot/commander_arming.py,
from the mode table), the land detector (commander_landing.py: touchdown makes the
rotors idle; a landing plan disarms COM_DISARM_LAND after it) and the GCS-loss
failsafe (commander_failsafe.py: NAV_DLL_ACT once per loss, armed in the air).
Arming in TAKEOFF or MISSION takes off at once; force (MAVLink's param2 = 21196)
arms or disarms in the air. A mission upload is refused while it is flown in the air.
HIL loss (the wiring says so) ends the flight: disarm and say so, and again when the
plant returns. Position loss (the estimate turning invalid armed in the air) -> LAND
once per loss, CRITICAL; the landing goes on if the estimate recovers.

Speeds in force: reset to the parameters at arming and by set_params; changed
by change_speed(). A mission's DO_CHANGE_SPEED items change them for that
mission only.

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import fields
from typing import Sequence

from autopilot.mission.items import MissionItem
from autopilot.navigation.mavcodes import GLOBAL_ABSOLUTE_FRAMES, GLOBAL_RELATIVE_FRAMES
from autopilot.navigation import (FlightParams, MissionError, Navigator, Speeds, check_speed,
                                  land_steps, mission_steps, rtl_steps, takeoff_steps)
from autopilot.commander_arming import SPEC, arm_refusal, disarm_refusal, mode_refusal
from autopilot.commander_failsafe import GcsWatch, dll_target
from autopilot.commander_landing import LandDetector
from autopilot.commander_types import (CommanderOutput, Event, EventKind, MissionState, Outcome, Result,
                                       Severity)
from autopilot.topics import FlightMode, LandedState, Reference, StateEstimate
from mqshared.flight_modes import Plan
from mqshared.geo import GeoOrigin

_ZERO = (0.0, 0.0, 0.0)


_OK = Result(Outcome.ACCEPTED)


def _denied(reason: str, code: str = "") -> Result:
    return Result(Outcome.DENIED, reason, code)


def _is_seq(value: object) -> bool:
    """A mission sequence number: an integral number (MAVLink carries them as floats)."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and value == int(value))


def _provisional_origin(items: Sequence[MissionItem]) -> GeoOrigin:
    """Stand-in home for checking a mission uploaded before the origin is known: the
    first global item's horizontal position (on the ground), else anywhere."""
    for item in items:
        if item.frame in GLOBAL_ABSOLUTE_FRAMES:
            return GeoOrigin(item.x * 1e-7, item.y * 1e-7, item.z)
        if item.frame in GLOBAL_RELATIVE_FRAMES and (item.x or item.y):
            return GeoOrigin(item.x * 1e-7, item.y * 1e-7, 0.0)
    return GeoOrigin(0.0, 0.0, 0.0)


_TAKEOFF_ALT_RANGE_M = next((f.metadata["min"], f.metadata["max"]) for f in fields(FlightParams)
                            if f.name == "takeoff_alt_m")
# A member read at every step as a module constant: an Enum member lookup costs ~80 ns (3.11).
_ON_GROUND = LandedState.ON_GROUND


def _flies(mode: FlightMode, plan: Plan) -> bool:
    return SPEC[mode].plan is plan


def _steps(plan: Plan, takeoff_alt_m: float, p: FlightParams) -> tuple:
    """The navigator steps of a plan other than MISSION."""
    if plan is Plan.TAKEOFF:
        return takeoff_steps(takeoff_alt_m)
    if plan is Plan.LAND:
        return land_steps()
    return rtl_steps(p.rtl_return_alt_m) if plan is Plan.RTL else ()


class Commander:
    def __init__(self, params: FlightParams, origin: GeoOrigin | None, hover_thrust_n: float):
        if not hover_thrust_n > 0.0:
            raise ValueError(f"hover thrust {hover_thrust_n!r} N must be positive")
        self._params, self._origin = params, origin
        self._speeds = Speeds.from_params(params)
        self._armed, self._mode = False, FlightMode.HOLD
        self._land = LandDetector(params, float(hover_thrust_n))
        self._gcs = GcsWatch()
        self._mission: tuple[MissionItem, ...] = ()
        self._flyable = False
        self._current, self._last_seq = 0, None
        self._mission_state = MissionState.NO_MISSION
        self._nav: Navigator | None = None
        self._nav_is_mission = False
        self._reported = 0
        self._t, self._est = 0.0, None
        self._hil, self._hil_flight_lost = False, False
        self._pos_lost = False
        self._ground_since = 0.0
        self._events: list[Event] = []

    # -- state ----------------------------------------------------------------
    armed = property(lambda self: self._armed)
    mode = property(lambda self: self._mode)
    landed_state = property(lambda self: self._land.state)
    mission = property(lambda self: self._mission)
    mission_current = property(lambda self: self._current)
    params = property(lambda self: self._params)

    def _emit(self, kind: EventKind, text: str, severity: Severity = Severity.INFO,
              seq: int | None = None) -> None:
        self._events.append(Event(kind, text, severity, self._t, seq))

    def _in_air(self) -> bool:
        return self._land.in_air

    # -- inputs from the wiring -------------------------------------------------
    def set_params(self, params: FlightParams) -> None:
        self._params = params
        self._land.set_params(params)
        self._speeds = Speeds.from_params(params)

    def set_origin(self, origin: GeoOrigin) -> None:
        """The local origin became known (the estimator's first GPS fixes). A mission
        stored before was checked against a provisional origin; check it again."""
        self._origin = origin
        if self._mission and not self.set_mission(self._mission).ok:
            self._mission, self._flyable = (), False
            self._mission_state = MissionState.NO_MISSION
            self._emit(EventKind.STATUS, "Mission dropped: it does not fit the home position",
                       Severity.WARNING)

    def set_hil_connected(self, connected: bool) -> None:
        if connected == self._hil:
            return
        self._hil = connected
        if not connected:
            if self._armed:
                self._hil_flight_lost = True
                self._disarm("HIL link lost: the flight is over", Severity.CRITICAL)
            else:
                self._emit(EventKind.STATUS, "HIL link lost: no sensor data", Severity.WARNING)
        elif self._hil_flight_lost:
            self._hil_flight_lost = False
            self._emit(EventKind.STATUS, "HIL link back: vehicle is disarmed, flight was lost",
                       Severity.WARNING)
        else:
            self._emit(EventKind.STATUS, "HIL link up")

    def gcs_message(self, now_wall_s: float) -> None:
        if self._gcs.heard(now_wall_s):
            self._emit(EventKind.FAILSAFE, "GCS link regained", Severity.NOTICE)

    # -- commands -------------------------------------------------------------
    def arm(self, force: bool = False) -> Result:
        if self._armed:
            return _OK
        refusal = arm_refusal(self._mode, hil=self._hil, estimate_valid=self._est is not None and self._est.valid,
                              flyable=self._flyable, in_air=self._in_air(), force=force)
        if refusal is not None:
            return _denied(refusal)
        self._armed = True
        self._speeds = Speeds.from_params(self._params)
        if _flies(self._mode, Plan.MISSION):
            self._restart_if_complete()
        self._ground_since = self._t
        self._emit(EventKind.ARMED, f"Armed in {self._mode.name}")
        self._plan(self._mode, self._params.takeoff_alt_m)
        return _OK

    def disarm(self, force: bool = False) -> Result:
        if not self._armed:
            return _OK
        refusal = disarm_refusal(in_air=self._in_air(), force=force)
        if refusal is not None:
            return _denied(refusal)
        self._disarm("forced in the air" if self._in_air() else "by command",
                     Severity.WARNING if self._in_air() else Severity.INFO)
        return _OK

    def _disarm(self, why: str, severity: Severity) -> None:
        self._armed, self._nav = False, None
        self._leave_mission()
        self._emit(EventKind.DISARMED, f"Disarmed: {why}", severity)
        self._set_mode(FlightMode.HOLD, why)

    def set_mode(self, mode: FlightMode) -> Result:
        if not isinstance(mode, FlightMode):
            return _denied(f"unknown mode {mode!r}")
        if mode is self._mode:
            return _OK
        refusal = mode_refusal(mode, flyable=self._flyable, armed=self._armed, in_air=self._in_air())
        if refusal is not None:
            return _denied(refusal)
        self._set_mode(mode, "by command")
        if _flies(mode, Plan.MISSION):
            self._restart_if_complete()
        if self._armed:
            self._plan(mode, self._params.takeoff_alt_m)
        return _OK

    def _set_mode(self, mode: FlightMode, why: str) -> None:
        if mode is self._mode:
            return
        if _flies(self._mode, Plan.MISSION):
            self._leave_mission()
        self._mode = mode
        self._emit(EventKind.MODE, f"Mode {mode.name} ({why})")

    def takeoff(self, alt_m: float | None = None) -> Result:
        """Climb to alt_m above home; None or NaN means MIS_TAKEOFF_ALT (MAVSDK sends
        NaN and sets the parameter instead)."""
        if not self._armed:
            return _denied("disarmed: arm first")
        alt = self._params.takeoff_alt_m if alt_m is None or math.isnan(alt_m) else alt_m
        lo, hi = _TAKEOFF_ALT_RANGE_M
        if not lo <= alt <= hi:
            return _denied(f"takeoff altitude {alt:g} m outside [{lo:g}, {hi:g}] m")
        self._set_mode(FlightMode.TAKEOFF, "by command")
        self._plan(FlightMode.TAKEOFF, alt)
        return _OK

    def land(self) -> Result:
        return self.set_mode(FlightMode.LAND) if self._armed else _denied("disarmed")

    def rtl(self) -> Result:
        return self.set_mode(FlightMode.RTL) if self._armed else _denied("disarmed")

    def mission_start(self, first_seq: int | None = None, last_seq: int | None = None) -> Result:
        """first_seq None: the current item. last_seq None, 0 or -1: to the end
        (MAVLink senders use 0/0 for "the whole mission")."""
        if not self._flyable:
            return _denied("no mission loaded")
        if not self._armed:
            return _denied("disarmed: arm first")
        n = len(self._mission)
        if not all(v is None or _is_seq(v) for v in (first_seq, last_seq)):
            return _denied(f"items {first_seq}..{last_seq} are not whole numbers")
        first = (0 if self._mission_state is MissionState.COMPLETE else self._current
                 ) if first_seq is None else int(first_seq)
        last = None if last_seq in (None, 0, -1) else int(last_seq)
        if not 0 <= first < n or (last is not None and not first <= last < n):
            return _denied(f"items {first_seq}..{last_seq} outside the mission of {n}")
        self._set_mode(FlightMode.MISSION, "mission start")
        self._current, self._last_seq = first, last
        self._mission_state = MissionState.NOT_STARTED
        self._plan(FlightMode.MISSION, self._params.takeoff_alt_m)
        return _OK

    def set_mission_current(self, seq: int) -> Result:
        if not _is_seq(seq) or not 0 <= seq < len(self._mission):
            return _denied(f"item {seq} outside the mission of {len(self._mission)}")
        seq = int(seq)
        self._current = seq
        if self._mission_state is MissionState.COMPLETE:
            self._mission_state = MissionState.NOT_STARTED
        if self._armed and _flies(self._mode, Plan.MISSION):
            self._plan(self._mode, self._params.takeoff_alt_m)
        self._emit(EventKind.MISSION_CURRENT, f"Mission item {seq} is current", Severity.DEBUG, seq)
        return _OK

    def change_speed(self, speed_type: float, speed_m_s: float) -> Result:
        reason = check_speed(speed_type, speed_m_s)
        if reason is not None:
            return _denied(reason)
        self._speeds = self._speeds.changed(int(speed_type), speed_m_s, Speeds.from_params(self._params))
        if self._nav is not None:
            self._nav.change_speed(self._t, int(speed_type), speed_m_s)
        return _OK

    def check_mission(self, items: Sequence[MissionItem]) -> Result:
        """Would set_mission(items) be accepted now? Changes nothing."""
        if self._armed and _flies(self._mode, Plan.MISSION) and self._in_air():
            return Result(Outcome.TEMPORARILY_REJECTED, "mission in progress: switch to HOLD first")
        try:
            mission_steps(tuple(items), self._origin or _provisional_origin(items), self._params)
        except MissionError as err:
            return _denied(str(err), err.code)
        return _OK

    def set_mission(self, items: Sequence[MissionItem]) -> Result:
        items = tuple(items)
        result = self.check_mission(items)
        if not result.ok:
            return result
        flyable = bool(mission_steps(items, self._origin or _provisional_origin(items), self._params))
        self._mission, self._flyable, self._current, self._last_seq = items, flyable, 0, None
        self._mission_state = MissionState.NOT_STARTED if flyable else MissionState.NO_MISSION
        self._emit(EventKind.STATUS, f"Mission of {len(items)} items stored")
        return _OK

    def note(self, text: str, severity: Severity = Severity.INFO) -> None:
        """A status line from the wiring, delivered with the next update()'s events."""
        self._emit(EventKind.STATUS, text, severity)

    # -- plans ----------------------------------------------------------------
    def _restart_if_complete(self) -> None:
        """A completed mission is flown again from its first item."""
        if self._mission_state is MissionState.COMPLETE:
            self._current, self._last_seq = 0, None
            self._mission_state = MissionState.NOT_STARTED

    def _leave_mission(self) -> None:
        if self._mission_state is MissionState.ACTIVE:
            self._mission_state = MissionState.PAUSED
        self._nav_is_mission = False

    def _plan(self, mode: FlightMode, takeoff_alt_m: float) -> None:
        est, p = self._est, self._params
        plan = SPEC[mode].plan
        yaw = self._nav.reference(self._t).yaw_rad if self._nav is not None else est.euler_rad[2]
        self._nav_is_mission = plan is Plan.MISSION
        if self._land.state is _ON_GROUND:
            self._ground_since = self._t
        if plan is not Plan.MISSION:
            self._nav = Navigator(_steps(plan, takeoff_alt_m, p), self._t, est.p_W_m, yaw, p, self._speeds)
            return
        self._nav = Navigator.for_mission(self._mission, self._origin, self._t, est.p_W_m, yaw, p,
                                          self._speeds, self._current, self._last_seq)
        self._reported = 0
        self._mission_state = MissionState.ACTIVE
        self._emit(EventKind.MISSION_CURRENT, f"Mission item {self._current} is current",
                   Severity.DEBUG, self._current)

    # -- the step -------------------------------------------------------------
    def update(self, t_s: float, estimate: StateEstimate, thrust_n: float,
               now_wall_s: float) -> CommanderOutput:
        self._t, self._est = t_s, estimate
        self._detect_landing(estimate, thrust_n if self._armed else 0.0)
        self._gcs_failsafe(now_wall_s)
        if not estimate.valid:
            self._position_failsafe()
        elif self._pos_lost:
            self._pos_lost = False
            self._emit(EventKind.FAILSAFE, "Position estimate valid again", Severity.NOTICE)
        ref = None
        if self._armed and self._nav is not None:
            ref = self._nav.update(t_s, estimate.p_W_m)
            if self._nav_is_mission:
                self._mission_progress()
            self._auto_disarm()
        landed = self._land.state
        idle = self._armed and landed is _ON_GROUND
        if not self._armed or idle:
            ref = Reference(round(t_s * 1e6), estimate.p_W_m, _ZERO, _ZERO, estimate.euler_rad[2])
        events = ()
        if self._events:
            events, self._events = tuple(self._events), []
        return CommanderOutput(ref, self._armed, idle, self._mode, landed, self._current,
                               len(self._mission), self._mission_state, events)

    def _wants_to_fly(self) -> bool:
        if self._nav is None or self._nav.landing:
            return False
        plan = SPEC[self._mode].plan
        return plan is Plan.TAKEOFF or (plan is Plan.MISSION and not self._nav.done)

    def _detect_landing(self, est: StateEstimate, thrust_n: float) -> None:
        descending = self._nav is not None and self._nav.landing
        change = self._land.update(self._t, est, thrust_n, self._armed, self._wants_to_fly(), descending)
        if change is not None:
            if change[0] is _ON_GROUND:
                self._ground_since = self._t
            self._emit(EventKind.LANDED_STATE, change[1])

    def _gcs_failsafe(self, now_wall_s: float) -> None:
        p = self._params
        if self._gcs.update(now_wall_s, p.gcs_loss_timeout_s):
            self._emit(EventKind.FAILSAFE, f"GCS link lost for {p.gcs_loss_timeout_s:g} s",
                       Severity.WARNING)
        if not (self._gcs.lost and self._armed and self._in_air()) or not self._gcs.take_action():
            return
        target = dll_target(p.gcs_loss_action, self._mode)
        if target is None:
            return
        self._set_mode(target, "GCS lost failsafe")
        self._emit(EventKind.FAILSAFE, f"GCS lost: failsafe {target.name}", Severity.CRITICAL)
        self._plan(target, p.takeoff_alt_m)

    def _position_failsafe(self) -> None:
        if self._pos_lost or not (self._armed and self._in_air()):
            return
        self._pos_lost = True
        if self._mode is FlightMode.LAND:
            self._emit(EventKind.FAILSAFE, "Position estimate lost: landing", Severity.CRITICAL)
            return
        self._set_mode(FlightMode.LAND, "position loss failsafe")
        self._emit(EventKind.FAILSAFE, "Position estimate lost: failsafe LAND", Severity.CRITICAL)
        self._plan(FlightMode.LAND, self._params.takeoff_alt_m)

    def _mission_progress(self) -> None:
        nav = self._nav
        if nav.reached_count > self._reported:
            for seq, _t in nav.reached[self._reported:]:
                self._emit(EventKind.ITEM_REACHED, f"Reached mission item {seq}", seq=seq)
            self._reported = nav.reached_count
        seq = nav.current_seq
        if seq is not None and seq != self._current:
            self._current = seq
            self._emit(EventKind.MISSION_CURRENT, f"Mission item {seq} is current", Severity.DEBUG, seq)
        if nav.done and self._mission_state is MissionState.ACTIVE:
            self._mission_state = MissionState.COMPLETE
            self._emit(EventKind.MISSION_DONE, "Mission complete")

    def _auto_disarm(self) -> None:
        if (self._land.state is _ON_GROUND and self._nav.landing
                and self._t - self._ground_since >= self._params.disarm_after_land_s):
            self._disarm("landed", Severity.INFO)
