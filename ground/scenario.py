"""Scenario files: what to fly, what to break, and what to expect (configs/scenarios/README.md).

Owns: the frozen Scenario schema and its strict loading (unknown keys are errors
naming the file and key; relative paths resolve against the scenario file), the
sim fault schedule a scenario implies (its times are measured from the mission
start, the sim's are absolute sim time), and judging a flight's results against
the scenario's expectations.

Must not: talk to a vehicle or start processes (ground/scenario_run.py does).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from ground.missions_format import MissionItem, MissionPlan, items_from_plan, load_mission
from mqshared.names import AXES, CONTROLLERS, ESTIMATE_AXES
from mqshared.strict_yaml import ConfigError, build, load_file

_TIME = {"min": 0.0, "max": 1e5}     # s of sim time: a day is more than any scenario flies


@dataclass(frozen=True)
class FaultEvent:
    t_s: float = field(metadata=_TIME)          # seconds after the mission start
    motor: int = field(metadata={"min": 1, "max": 6})
    loss: float = field(metadata={"min": 0.0, "max": 1.0})   # beta: 0 healthy, 1 total loss


@dataclass(frozen=True)
class PlantChange:
    t_s: float = field(metadata=_TIME)
    mass_scale: float = field(default=1.0, metadata={"min": 0.1, "max": 10.0})
    inertia_scale: float = field(default=1.0, metadata={"min": 0.1, "max": 10.0})


@dataclass(frozen=True)
class SensorFault:
    """A sensor fault from t_s (after the mission start): the sim's schedule entry (sim/faults.py)."""

    t_s: float = field(metadata={"min": 0.0})
    unit: Literal["gps", "mag", "baro", "accel", "gyro"] = "gps"
    kind: Literal["ok", "off", "stuck", "garbage", "wrong"] = "ok"
    value: float | None = None       # WRONG's size: gps jump north (m), mag disturbance (G), baro offset (m)


@dataclass(frozen=True)
class WindSpec:
    """The sim's wind (rigid model; sim/physics/wind.py): ArduPilot's SIM_WIND_SPD / _DIR / _TURB.
    A wind block also turns on quadratic body drag (the airframe's linear drag, 1e-3 N s/m,
    makes 3 m/s of wind a 3 mN force): C_d A = 0.05 m^2 is a 0.5 m class multirotor's."""

    speed_m_s: float = field(default=0.0, metadata={"min": 0.0, "max": 40.0})
    direction_deg: float = field(default=0.0, metadata={"min": -360.0, "max": 360.0})   # blowing FROM
    turbulence: float = field(default=0.0, metadata={"min": 0.0, "max": 10.0})       # m/s, 1-sigma gust
    drag_area_m2: float = field(default=0.05, metadata={"min": 0.0, "max": 1.0})


@dataclass(frozen=True)
class AxisValues:
    """One number per axis (m s or rad s for IAE, m or rad for errors); null = not judged."""

    x: float | None = None
    y: float | None = None
    z: float | None = None
    phi: float | None = None
    theta: float | None = None
    psi: float | None = None


@dataclass(frozen=True)
class NedValues:
    """One number per NED axis (the position estimate's error IAE, m s); null = not judged."""

    north: float | None = None
    east: float | None = None
    down: float | None = None


@dataclass(frozen=True)
class Expectations:
    """What a scenario claims. The *_min forms pin a claimed FAILURE (e.g. Task 4: honest
    physics cannot hold position), so that a too-good result is caught as well."""

    no_crash: bool = True
    mission_completed: bool = False
    iae_max: AxisValues = AxisValues()
    max_error: AxisValues = AxisValues()
    iae_min: AxisValues = AxisValues()
    max_error_min: AxisValues = AxisValues()
    # rotor-fault detection (report.json "fdi"; ground/fdi_report.py): every faulted rotor
    # decided within this delay, its final estimate within this error of the true beta,
    # and no false alarm; null = not judged
    fdi_max_delay_s: float | None = field(default=None, metadata={"min": 0.0})
    fdi_max_error: float | None = field(default=None, metadata={"min": 0.0, "max": 1.0})
    # max_error and max_error_min judged from this time (s after the mission start) to the end
    # of the window instead of over all of it (e.g. 5 s after a fault); null = the whole window
    max_error_from_s: float | None = field(default=None, metadata={"min": 0.0})
    # the largest horizontal distance sqrt(e_x^2 + e_y^2) from the reference (m), over the
    # same part of the window as max_error; null = not judged
    max_horizontal_error: float | None = field(default=None, metadata={"min": 0.0})
    # the vehicle said "Disarmed: landed" (its land detector, after the mission's landing)
    landed_and_disarmed: bool = False
    # the vehicle's position estimate against the truth (report.json estimate_error_iae)
    estimate_error_iae_max: NedValues = NedValues()


@dataclass(frozen=True)
class PaperTable:
    """The paper's published IAE for this task (Table 3), per controller."""

    at2fbc: AxisValues | None = None
    gfdtsmc: AxisValues | None = None
    ibsmc: AxisValues | None = None
    bc: AxisValues | None = None


@dataclass(frozen=True)
class Scenario:
    name: str
    mission: Any                        # a mission file path (YAML path format or QGC WPL) or an inline plan
    duration_s: float = field(metadata={**_TIME, "min": 0.1})   # the judged window after the mission start
    description: str = ""
    run_s: float | None = field(default=None, metadata={**_TIME, "min": 0.1})   # flight length; default duration + 10 s
    controller: str = "at2fbc"
    gains: str | None = None            # the controller's gains file (relative to the scenario); default its own
    # The vehicle's NOMINAL airframe (relative to the scenario; default the bundled one). The paper
    # plant's scenarios name nominal_airframe_eq2.yaml: its spin signs are Eq. (2)'s, as that plant's.
    nominal_airframe: str | None = None
    fault_model: Literal["rotor", "box1_literal", "hover_bias"] = "rotor"   # how a loss acts (mq-sim --fault-model)
    estimator: Literal["ekf", "complementary", "truth"] = "ekf"
    ftc: bool = False                   # active fault tolerance (mq-autopilot --ftc; autopilot/fault_manager.py)
    model: Literal["rigid", "paper"] = "rigid"
    noise: bool = True
    seed: int = field(default=1, metadata={"min": 0})
    initial_yaw_rad: float = field(default=0.0, metadata={"min": -math.pi, "max": math.pi})
    start_at_s: float = field(default=3.0, metadata=_TIME)   # sim time of the mission start
    faults: tuple[FaultEvent, ...] = ()
    plant_changes: tuple[PlantChange, ...] = ()
    sensor_faults: tuple[SensorFault, ...] = ()
    wind: WindSpec | None = None
    expectations: Expectations = Expectations()
    paper: PaperTable = PaperTable()
    source: str = ""                    # set by load_scenario: the file it came from

    @property
    def flight_s(self) -> float:
        return self.run_s if self.run_s is not None else self.duration_s + 10.0


def load_scenario(path: str | Path) -> tuple[Scenario, tuple[MissionItem, ...]]:
    """The scenario in ``path`` and its mission items; ConfigError (one line) for bad input."""
    path = Path(path)
    scn = load_file(path, Scenario)
    if scn.controller not in CONTROLLERS:
        raise ConfigError(f"{path}: controller: {scn.controller!r} is not one of {', '.join(CONTROLLERS)}")
    if scn.wind is not None and scn.model != "rigid":
        raise ConfigError(f"{path}: wind: needs model rigid (the paper model has no drag on v)")
    if scn.run_s is not None and scn.run_s < scn.duration_s:
        raise ConfigError(f"{path}: run_s: {scn.run_s:g} s is shorter than duration_s {scn.duration_s:g} s")
    if isinstance(scn.mission, str):
        items = load_mission(path.parent / scn.mission)
    elif isinstance(scn.mission, dict):
        items = items_from_plan(build(MissionPlan, scn.mission, source=str(path), prefix="mission"))
    else:
        raise ConfigError(f"{path}: mission: expected a file name or a mission plan mapping")
    for key in ("gains", "nominal_airframe"):
        if getattr(scn, key) is not None:
            file = (path.parent / getattr(scn, key)).resolve()
            if not file.is_file():
                raise ConfigError(f"{path}: {key}: {file}: file not found")
            scn = replace(scn, **{key: str(file)})
    return replace(scn, source=str(path)), items


def sim_schedule_yaml(scn: Scenario) -> str:
    """The sim's fault-schedule file (sim/faults.py format) on absolute sim time."""
    lines = ["# written by mq-scenario from " + (scn.source or scn.name) + ": times = start_at_s + scenario time",
             "faults:"]
    lines += [f"  - {{t_s: {scn.start_at_s + f.t_s!r}, motor: {f.motor}, loss: {f.loss!r}}}" for f in scn.faults]
    if not scn.faults:
        lines[-1] = "faults: []"
    if scn.plant_changes:
        lines.append("plant_changes:")
        lines += [f"  - {{t_s: {scn.start_at_s + c.t_s!r}, mass_scale: {c.mass_scale!r}, "
                  f"inertia_scale: {c.inertia_scale!r}}}" for c in scn.plant_changes]
    if scn.sensor_faults:
        lines.append("sensor_faults:")
        # Quoted: YAML 1.1 reads a bare off as false.
        lines += [f"  - {{t_s: {scn.start_at_s + f.t_s!r}, unit: {f.unit}, kind: \"{f.kind}\""
                  + (f", value: {f.value!r}}}" if f.value is not None else "}") for f in scn.sensor_faults]
    return "\n".join(lines) + "\n"


def sim_wind_args(scn: Scenario) -> list[str]:
    """The sim's command-line flags for the scenario's wind (none without a wind block)."""
    w = scn.wind
    if w is None:
        return []
    if scn.model != "rigid":
        raise ConfigError(f"{scn.source or scn.name}: wind: needs model rigid (the paper model has no drag on v)")
    return ["--wind-speed", repr(w.speed_m_s), "--wind-dir", repr(w.direction_deg),
            "--wind-turb", repr(w.turbulence), "--drag-area", repr(w.drag_area_m2)]


def judge(exp: Expectations, iae: dict, max_abs_error: dict, crashed: bool, completed: bool,
          max_horizontal_error_m: float | None = None) -> list[dict]:
    """[{name, limit, value, passed}] for every expectation the scenario states."""
    out = []
    if exp.no_crash:
        out.append({"name": "no_crash", "limit": True, "value": not crashed, "passed": not crashed})
    if exp.mission_completed:
        out.append({"name": "mission_completed", "limit": True, "value": completed, "passed": completed})
    for label, limits, values, at_most in (("iae_max", exp.iae_max, iae, True),
                                           ("max_error", exp.max_error, max_abs_error, True),
                                           ("iae_min", exp.iae_min, iae, False),
                                           ("max_error_min", exp.max_error_min, max_abs_error, False)):
        for axis in AXES:
            limit = getattr(limits, axis)
            if limit is None:
                continue
            value = values.get(axis)
            passed = value is not None and math.isfinite(value) and (value <= limit if at_most else value >= limit)
            out.append({"name": f"{label}.{axis}", "limit": limit, "value": value, "passed": passed})
    if exp.max_horizontal_error is not None:
        v = max_horizontal_error_m
        ok = v is not None and math.isfinite(v) and v <= exp.max_horizontal_error
        out.append({"name": "max_horizontal_error", "limit": exp.max_horizontal_error, "value": v, "passed": ok})
    return out


def judge_estimate(exp: Expectations, estimate_error_iae: dict | None) -> list[dict]:
    """[{name, limit, value, passed}] for each estimate_error_iae_max axis stated; a log
    without an estimate fails them."""
    out = []
    for axis in ESTIMATE_AXES:
        limit = getattr(exp.estimate_error_iae_max, axis)
        if limit is None:
            continue
        value = None if estimate_error_iae is None else estimate_error_iae.get(axis)
        passed = value is not None and math.isfinite(value) and value <= limit
        out.append({"name": f"estimate_error_iae_max.{axis}", "limit": limit, "value": value, "passed": passed})
    return out
