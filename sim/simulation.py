"""The simulation core: plant + faults + sensors + the sim's parameters, on integer sim time.

Owns: sim time (integer microseconds; the sim owns time, DESIGN 1), one HIL
period = ``steps_per_period`` physics steps, and every way beta_i changes:
- the schedule file (sim/faults.py),
- the parameters SIM_MOTn_LOSS (beta_n now), SIM_MOTn_TLOSS/SIM_MOTn_AT_S (a
  timed slot: apply TLOSS at sim time AT_S; negative = none, reset to -1 when
  it fires; a time already past fires at the next physics step),
- commands (sim/link/services.py sets SIM_MOTn_LOSS).
Wind (rigid model): SIM_WIND_SPD / SIM_WIND_DIR / SIM_WIND_TURB (ArduPilot's
names) and SIM_DRAG_CDA set the Wind model (sim/physics/wind.py), which is
stepped once per HIL period and handed to the plant as its air velocity.
All of them go through the SIM_MOTn_LOSS parameter, so the parameter always
equals the plant's beta_n. Sensor faults likewise go through SIM_<UNIT>_FAIL
(GPS, MAG, BARO, ACC, GYR; a FAILURE_TYPE value, one the sensors do not model is
refused with a reason) and the WRONG magnitudes SIM_GPS_GLITCH, SIM_GPS_DRIFT,
SIM_MAG_DIST and SIM_BARO_OFS (sim/sensors.py), from the schedule's
sensor_faults, PARAM_SET or MAV_CMD_INJECT_FAILURE. Events act at the start of the first physics step
whose start time is >= their time. Things worth telling the operator (fault
changes, plant changes, a crash) are queued in ``notices`` as (level, text);
the link turns them into STATUSTEXT and stdout lines.

Also converts HIL_ACTUATOR_CONTROLS' normalised commands to rad/s:
W_cmd,i = controls[i-1] * W_max,i; NaN -> 0 and values outside [0, 1] are
clamped, both counted in ``bad_controls``. Disarmed -> all motors 0.

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from mqshared.airframe import N_ROTORS
from mqshared.names import (MOTOR_LOSS_PARAM, motor_loss_param, motor_loss_time_param,
                            motor_timed_loss_param)
from mqshared.params import ParamSpec, ParamStore
from sim.faults import FaultSchedule, Timeline, to_usec
from sim.physics.plant import Plant
from sim.physics.wind import Wind
from sim.sensors import FAULT_NAMES, SENSOR_UNITS, SUPPORTED, SensorSuite

AT_S_MAX = 1.0e6
AIR_DENSITY_KG_M3 = 1.225          # ISA sea level, for the quadratic body drag
WIND_PARAMS = ("SIM_WIND_SPD", "SIM_WIND_DIR", "SIM_WIND_TURB", "SIM_DRAG_CDA")
# Parameter of each sensor unit's fault kind, and of the WRONG magnitudes (sensor attribute).
FAIL_PARAM = dict(zip(SENSOR_UNITS, ("SIM_GPS_FAIL", "SIM_MAG_FAIL", "SIM_BARO_FAIL", "SIM_ACC_FAIL",
                                     "SIM_GYR_FAIL")))
_UNIT_OF_PARAM = {v: k for k, v in FAIL_PARAM.items()}
_MAGNITUDES = {"SIM_GPS_GLITCH": "gps_glitch_m", "SIM_GPS_DRIFT": "gps_drift_m_s",
               "SIM_MAG_DIST": "mag_disturbance_gauss", "SIM_BARO_OFS": "baro_offset_m"}
_WRONG_PARAM = {"gps": "SIM_GPS_GLITCH", "mag": "SIM_MAG_DIST", "baro": "SIM_BARO_OFS"}


def sim_param_specs() -> list[ParamSpec]:
    specs = []
    for n in range(1, N_ROTORS + 1):
        specs += [
            ParamSpec(motor_loss_param(n), 0.0, 0.0, 1.0, "",
                      f"Motor {n} loss of effectiveness beta (0 healthy, 1 total loss), now"),
            ParamSpec(motor_timed_loss_param(n), 0.0, 0.0, 1.0, "",
                      f"Motor {n} beta to apply at SIM_MOT{n}_AT_S"),
            ParamSpec(motor_loss_time_param(n), -1.0, -1.0, AT_S_MAX, "s",
                      f"Sim time to apply SIM_MOT{n}_TLOSS (negative = none)"),
        ]
    for unit, name in FAIL_PARAM.items():
        specs.append(ParamSpec(name, 0, 0, 4, "", f"{unit} fault: FAILURE_TYPE 0 ok, 1 off, 2 stuck, "
                                                  "3 garbage, 4 wrong", is_int=True))
    specs += [ParamSpec("SIM_GPS_GLITCH", 10.0, -1000.0, 1000.0, "m", "GPS WRONG: position jump north"),
              ParamSpec("SIM_GPS_DRIFT", 0.0, -10.0, 10.0, "m/s", "GPS WRONG: drift north, from the fault"),
              ParamSpec("SIM_MAG_DIST", 0.15, -2.0, 2.0, "G", "mag WRONG: disturbance along body y"),
              ParamSpec("SIM_BARO_OFS", 5.0, -1000.0, 1000.0, "m", "baro WRONG: altitude offset")]
    specs += [
        ParamSpec("SIM_WIND_SPD", 0.0, 0.0, 40.0, "m/s", "Steady wind speed (rigid model)"),
        ParamSpec("SIM_WIND_DIR", 0.0, -360.0, 360.0, "deg", "Direction the wind blows FROM (0 north, 90 east)"),
        ParamSpec("SIM_WIND_TURB", 0.0, 0.0, 10.0, "m/s", "Dryden turbulence, 1-sigma horizontal gust"),
        ParamSpec("SIM_DRAG_CDA", 0.0, 0.0, 1.0, "m^2",
                  "Quadratic body drag area C_d A on the air-relative velocity (0: the airframe's linear drag only)"),
    ]
    return specs


def _refuse_unmodelled(name: str, value: float) -> str | None:
    unit = _UNIT_OF_PARAM.get(name)
    if unit is not None and int(value) == value and int(value) not in SUPPORTED[unit]:
        return f"{name}: {unit} {FAULT_NAMES[int(value)]} is not simulated"
    return None


class Simulation:
    """One vehicle's simulation, advanced one HIL period at a time."""

    def __init__(self, plant: Plant, sensors: SensorSuite, schedule: FaultSchedule,
                 physics_dt_usec: int, steps_per_period: int, wind: Wind | None = None):
        if abs(plant.dt_s * 1e6 - physics_dt_usec) > 1e-6:
            raise ValueError("plant.dt_s and physics_dt_usec disagree")
        self.plant = plant
        self.sensors = sensors
        self.physics_dt_usec = physics_dt_usec
        self.steps_per_period = steps_per_period
        self.period_usec = physics_dt_usec * steps_per_period
        self.params = ParamStore(sim_param_specs())
        self.params.add_validator(self._check_param)
        self.params.on_change(self._on_param)
        self.params.add_validator(_refuse_unmodelled)
        self.notices: list[tuple[str, str]] = []
        self.bad_controls = 0
        self.steps = 0
        self._wind = wind
        self._timeline = Timeline(schedule)
        self._w_max = plant.airframe.rotors.speed_max_rad_s
        self._was_crashed = plant.crashed
        self._next_due = self._compute_next_due()

    @property
    def time_usec(self) -> int:
        return self.steps * self.physics_dt_usec

    def sense(self):
        """(truth, SensorReading, GpsReading or None) at the current sim time."""
        truth = self.plant.truth()
        reading, gps = self.sensors.sample(truth, self.time_usec)
        return truth, reading, gps

    def command_from_controls(self, controls, armed: bool) -> tuple[float, ...]:
        """HIL_ACTUATOR_CONTROLS.controls[0..5] -> W_cmd (rad/s) per motor."""
        if not armed:
            return (0.0,) * N_ROTORS
        out = []
        for c, w_max in zip(controls, self._w_max):
            if not 0.0 <= c <= 1.0:
                self.bad_controls += 1
                c = 1.0 if c > 1.0 else 0.0          # NaN compares False: 0
            out.append(c * w_max)
        return tuple(out)

    def advance(self, w_cmd_rad_s) -> None:
        """Run one HIL period of physics steps with the same rotor command."""
        if self._wind is not None and self._wind.active:
            self.plant.set_air(self._wind.step())
        step = self.plant.step
        n = self.steps_per_period
        if self._next_due > (self.steps + n - 1) * self.physics_dt_usec:
            for _ in range(n):          # no event in this period: the common case
                step(w_cmd_rad_s)
            self.steps += n
        else:
            for _ in range(n):
                if self.time_usec >= self._next_due:
                    self._apply_due()
                step(w_cmd_rad_s)
                self.steps += 1
        if self.plant.crashed and not self._was_crashed:
            self._was_crashed = True
            self.notices.append(("critical", f"sim: CRASH {self.plant.crash_reason}"))

    # ---- events -----------------------------------------------------------
    def _apply_due(self) -> None:
        now = self.time_usec
        for _, kind, event in self._timeline.pop_due(now):
            if kind == "fault":
                self.params.set(motor_loss_param(event.motor), event.loss)
            elif kind == "sensor":
                if event.value is not None and event.unit in _WRONG_PARAM:
                    self.params.set(_WRONG_PARAM[event.unit], event.value)
                reason = self.params.set(FAIL_PARAM[event.unit], FAULT_NAMES.index(event.kind))
                if reason is not None:
                    self.notices.append(("warning", f"sim: schedule: {reason}"))
            else:
                self.plant.set_mass_inertia_scale(event.mass_scale, event.inertia_scale)
                self.notices.append(("notice", f"sim: t={now * 1e-6:.3f} s mass x{event.mass_scale:g} "
                                               f"inertia x{event.inertia_scale:g}"))
        for n in range(1, N_ROTORS + 1):
            at_s = self.params.get(motor_loss_time_param(n))
            if at_s >= 0.0 and to_usec(at_s) <= now:
                self.params.set(motor_loss_time_param(n), -1.0)
                self.params.set(motor_loss_param(n), self.params.get(motor_timed_loss_param(n)))
        self._next_due = self._compute_next_due()

    def _compute_next_due(self) -> float:
        due = self._timeline.next_usec
        for n in range(1, N_ROTORS + 1):
            at_s = self.params.get(motor_loss_time_param(n))
            if at_s >= 0.0:
                due = min(due, to_usec(at_s))
        return due

    def _on_param(self, name: str, value: float) -> None:
        if name in WIND_PARAMS:
            self._set_wind()
            return
        unit = _UNIT_OF_PARAM.get(name)
        if unit is not None:
            kind = int(value)
            if self.sensors.fault(unit) != kind:
                self.sensors.set_fault(unit, kind, self.time_usec)
                self.notices.append(("notice", f"sim: t={self.time_usec * 1e-6:.3f} s {unit} fault "
                                               f"{FAULT_NAMES[kind]}"))
        elif name in _MAGNITUDES:
            setattr(self.sensors, _MAGNITUDES[name], value)
        elif (match := MOTOR_LOSS_PARAM.match(name)):
            motor = int(match.group(1))
            if self.plant.losses()[motor - 1] != value:
                self.plant.set_loss(motor, value)
                self.notices.append(("notice", f"sim: t={self.time_usec * 1e-6:.3f} s motor {motor} "
                                               f"loss beta={value:.3g}"))
        else:
            self._next_due = self._compute_next_due()

    def _check_param(self, name: str, value: float) -> str | None:
        """Refuse wind where it cannot act (before anything changes)."""
        if name in WIND_PARAMS and name != "SIM_WIND_DIR" and value > 0.0:
            if not self.plant.supports_wind:
                return f"{name}: wind and body drag need the rigid model"
            if self._wind is None:
                return f"{name}: this simulation was built without a wind model"
        return None

    def _set_wind(self) -> None:
        if self._wind is None:
            return
        get = self.params.get
        quad = 0.5 * AIR_DENSITY_KG_M3 * get("SIM_DRAG_CDA")
        self._wind.set(get("SIM_WIND_SPD"), get("SIM_WIND_DIR"), get("SIM_WIND_TURB"))
        self.plant.set_air(self._wind.step() if self._wind.active else (0.0, 0.0, 0.0), quad)
        self.notices.append(("notice", f"sim: t={self.time_usec * 1e-6:.3f} s wind {get('SIM_WIND_SPD'):g} m/s "
                                       f"from {get('SIM_WIND_DIR'):g} deg, turbulence {get('SIM_WIND_TURB'):g} m/s, "
                                       f"drag area {get('SIM_DRAG_CDA'):g} m^2"))
