"""Fault schedules: when each rotor loses effectiveness, when mass/inertia change, and sensor faults.

Owns: the schedule file format (configs/faults/*.yaml, loaded strictly), the
``--loss 1=0.95,2=0.95`` shorthand, and the Timeline that releases events in
sim time. beta_i is Eq. (4)-(5)'s loss of effectiveness of rotor i: 0 healthy,
1 total loss; it multiplies that rotor's thrust and reaction torque in the plant
only (DESIGN 4, erratum 6).

File format:
    faults:          # beta_i from t_s on
      - {t_s: 15.0, motor: 1, loss: 0.95}
    plant_changes:   # optional; scales of the airframe file's mass and inertia
      - {t_s: 10.0, mass_scale: 1.2, inertia_scale: 1.2}
    sensor_faults:   # optional; unit gps|mag|baro|accel|gyro, kind ok|"off"|stuck|garbage|wrong
                     # ("off" quoted: YAML reads a bare off as false)
      - {t_s: 20.0, unit: gps, kind: wrong, value: 10.0}   # value: the WRONG magnitude
                     # (gps: jump north, m; mag: disturbance, G; baro: offset, m), see sim/sensors.py

An event at t_s acts at the start of the first physics step whose start time is
>= t_s, so it lands on exact sim time whatever the lockstep speed. Times are
compared in integer microseconds.

Units: seconds of sim time, dimensionless beta and scales.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from typing import Literal

from mqshared.airframe import N_ROTORS
from mqshared.strict_yaml import load_file

HEALTHY = (0.0,) * N_ROTORS


MAX_EVENT_TIME_S = 1e6       # ~11.6 days of sim time; keeps the microsecond clock exact


@dataclass(frozen=True)
class FaultEvent:
    t_s: float = field(metadata={"min": 0.0, "max": MAX_EVENT_TIME_S})
    motor: int = field(metadata={"min": 1, "max": N_ROTORS})
    loss: float = field(metadata={"min": 0.0, "max": 1.0})


@dataclass(frozen=True)
class PlantChange:
    t_s: float = field(metadata={"min": 0.0, "max": MAX_EVENT_TIME_S})
    mass_scale: float = field(metadata={"min": 0.1, "max": 10.0})
    inertia_scale: float = field(metadata={"min": 0.1, "max": 10.0})


@dataclass(frozen=True)
class SensorFault:
    t_s: float = field(metadata={"min": 0.0})
    unit: Literal["gps", "mag", "baro", "accel", "gyro"] = "gps"
    kind: Literal["ok", "off", "stuck", "garbage", "wrong"] = "ok"
    value: float | None = None


@dataclass(frozen=True)
class FaultSchedule:
    faults: tuple[FaultEvent, ...] = ()
    plant_changes: tuple[PlantChange, ...] = ()
    sensor_faults: tuple[SensorFault, ...] = ()


def load_fault_schedule(path: str | Path) -> FaultSchedule:
    """Read a schedule file strictly (ConfigError names the file and key)."""
    return load_file(path, FaultSchedule)


def parse_losses(text: str) -> tuple[float, ...]:
    """``"1=0.95,2=0.95,5=0.5"`` -> (beta_1..beta_6); ValueError with a one-line reason."""
    losses = list(HEALTHY)
    for item in filter(None, (part.strip() for part in text.split(","))):
        motor_text, sep, loss_text = item.partition("=")
        try:
            motor, loss = int(motor_text), float(loss_text)
        except ValueError:
            raise ValueError(f"--loss {item!r}: expected MOTOR=LOSS, e.g. 1=0.95") from None
        if not sep or not 1 <= motor <= N_ROTORS:
            raise ValueError(f"--loss {item!r}: motor must be 1..{N_ROTORS}")
        if not (math.isfinite(loss) and 0.0 <= loss <= 1.0):
            raise ValueError(f"--loss {item!r}: loss must be in [0, 1]")
        losses[motor - 1] = loss
    return tuple(losses)


def to_usec(t_s: float) -> int:
    """Event time in integer microseconds, rounded up (never early)."""
    return math.ceil(round(t_s * 1e6, 3))


@dataclass(frozen=True)
class ScheduleState:
    """What the plant looks like from ``t_s`` until the next event."""

    t_s: float
    losses: tuple[float, ...]
    mass_scale: float
    inertia_scale: float


def schedule_states(schedule: FaultSchedule) -> list[ScheduleState]:
    """Every distinct plant configuration the schedule goes through, from t = 0."""
    losses, scales = list(HEALTHY), (1.0, 1.0)
    states = [ScheduleState(0.0, HEALTHY, 1.0, 1.0)]
    for t_usec, kind, event in Timeline(schedule).events:
        if kind == "fault":
            losses[event.motor - 1] = event.loss
        elif kind == "sensor":
            continue
        else:
            scales = (event.mass_scale, event.inertia_scale)
        state = ScheduleState(t_usec * 1e-6, tuple(losses), *scales)
        if states[-1].t_s == state.t_s:
            states[-1] = state
        else:
            states.append(state)
    return states


class Timeline:
    """A schedule's events in time order (file order within a time)."""

    def __init__(self, schedule: FaultSchedule):
        tagged = [(to_usec(e.t_s), i, "fault", e) for i, e in enumerate(schedule.faults)]
        tagged += [(to_usec(c.t_s), len(tagged) + i, "plant", c) for i, c in enumerate(schedule.plant_changes)]
        tagged += [(to_usec(f.t_s), len(tagged) + i, "sensor", f) for i, f in enumerate(schedule.sensor_faults)]
        self.events = [(t, kind, e) for t, _, kind, e in sorted(tagged, key=lambda x: x[:2])]
        self._next = 0

    @property
    def next_usec(self) -> float:
        """Time of the next pending event (inf when none is left)."""
        return self.events[self._next][0] if self._next < len(self.events) else math.inf

    def pop_due(self, time_usec: int) -> list[tuple[int, str, object]]:
        """Remove and return the events due at or before ``time_usec``."""
        due = []
        while self._next < len(self.events) and self.events[self._next][0] <= time_usec:
            due.append(self.events[self._next])
            self._next += 1
        return due
