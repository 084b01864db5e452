"""The autopilot's controllers: AT2FBC (the paper's) and four baselines, chosen by name.

Start here. ``make_controller(name, airframe, gains)`` builds one of
CONTROLLERS from the autopilot's NOMINAL airframe and a frozen gains dataclass
(autopilot/settings.py ``load_gains(name)`` reads configs/controllers/<name>.yaml
strictly; this package reads no files). Every controller has the same shape:

    update(t_s, dt_s, est: StateEstimate, ref: Reference) -> Wrench   # U1..U4 of Eq. (3)
    adapt()                     # the last update()'s adaptive-law step (AT2FBC), off the
                                # critical path; update() runs it itself if nobody did
    reset()                     # clears adaptive and integral state
    set_gains(gains)            # live retune (PARAM_SET), keeps adaptive state
    diagnostics() -> dict[str, float]
    name, gains, tilt_setpoint  # True: diagnostics() has phi_d, theta_d

Gains fields carry MAVLink parameter metadata:
``mqshared.params.specs_from_dataclass(type(gains), gains)``.

Modules: fuzzy.py (interval type-2 fuzzy systems, exact KM), at2fbc.py,
backstepping.py (bc), ibsmc.py, gfdtsmc.py, pid.py, common.py (shared helpers).
Nothing here receives beta, the plant's parameters or the fault schedule.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from typing import Protocol

from mqshared.airframe import Airframe
from mqshared.names import CONTROLLERS
from autopilot.control.at2fbc import AT2FBC, AT2FBCGains
from autopilot.control.backstepping import BCGains, Backstepping
from autopilot.control.common import Nominal
from autopilot.control.gfdtsmc import GFDTSMC, GFDTSMCGains
from autopilot.control.ibsmc import IBSMC, IBSMCGains
from autopilot.control.pid import PIDGains, CascadedPID
from autopilot.topics import Reference, StateEstimate, Wrench

_KINDS = {
    "at2fbc": (AT2FBC, AT2FBCGains),
    "bc": (Backstepping, BCGains),
    "ibsmc": (IBSMC, IBSMCGains),
    "gfdtsmc": (GFDTSMC, GFDTSMCGains),
    "pid": (CascadedPID, PIDGains),
}

class Controller(Protocol):
    name: str
    gains: object
    # Whether diagnostics() reports the roll/pitch setpoint (phi_d, theta_d) after an update.
    tilt_setpoint: bool

    def update(self, t_s: float, dt_s: float, est: StateEstimate, ref: Reference) -> Wrench: ...
    def adapt(self) -> None: ...
    def reset(self) -> None: ...
    def set_gains(self, gains) -> None: ...
    def diagnostics(self) -> dict[str, float]: ...


def _kind(name: str):
    if name not in _KINDS:
        raise ValueError(f"unknown controller {name!r} (expected one of {', '.join(CONTROLLERS)})")
    return _KINDS[name]


def gains_class(name: str) -> type:
    """The frozen gains dataclass of controller ``name``."""
    return _kind(name)[1]


def make_controller(name: str, airframe: Airframe, gains) -> Controller:
    """Controller ``name`` for the NOMINAL ``airframe`` with ``gains`` (its gains dataclass)."""
    ctor, cls = _kind(name)
    if not isinstance(gains, cls):
        raise ValueError(f"{name}: gains must be {cls.__name__}, got {type(gains).__name__}")
    return ctor(Nominal.from_airframe(airframe), gains)


__all__ = ["CONTROLLERS", "Controller", "gains_class", "make_controller"]
