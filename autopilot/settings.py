"""What one autopilot process runs with: controller, estimator, models and tuning.

Owns: VehicleSettings (frozen) and ``load_settings``, which reads the
autopilot's own data files strictly - its NOMINAL airframe
(configs/autopilot/nominal_airframe.yaml; never the plant's), the controller's
gains (configs/controllers/<name>.yaml), the flight-logic parameters
(configs/autopilot/flight.yaml) and the estimator tuning
(configs/autopilot/estimator.yaml). Default files are the bundled ones
(mqshared/resources.py), so the program works from any directory and from a wheel.
The autopilot's file reads all live here: its pure layers read no files.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path

from autopilot.control import CONTROLLERS, gains_class
from autopilot.control.spin import SpinGains
from autopilot.estimation import ESTIMATORS, EstimatorConfig
from autopilot.navigation import FlightParams
from mqshared.airframe import Airframe, load_airframe
from mqshared.resources import config_path
from mqshared.strict_yaml import ConfigError, load_file, parse_text, read_text


def load_gains(name: str, path: str | Path | None = None):
    """Gains of controller ``name`` from ``path`` (default: the bundled <name>.yaml), strictly."""
    cls = gains_class(name)
    return load_file(Path(path) if path is not None else config_path("controllers", f"{name}.yaml"), cls)


def load_estimator_config(path: str | Path | None = None) -> EstimatorConfig:
    """The estimator tuning (default: the bundled estimator.yaml), strictly."""
    return load_file(path if path is not None else config_path("autopilot", "estimator.yaml"), EstimatorConfig)


def load_flight_params(path: str | Path | None = None) -> FlightParams:
    """FlightParams from a YAML file whose keys are the field names (default: the bundled flight.yaml).

    Strict: unknown keys, wrong types, out-of-range values AND missing keys are
    ConfigErrors naming the file and key (the field defaults exist only so tests
    can build variants; the file must say every value).
    """
    path = Path(path) if path is not None else config_path("autopilot", "flight.yaml")
    params = load_file(path, FlightParams)
    data = parse_text(read_text(path), str(path)) or {}      # a mapping: load_file checked it
    for f in fields(FlightParams):
        if f.name not in data:
            raise ConfigError(f"{path}: {f.name}: missing key")
    return params


def load_nominal_airframe(path: str | Path | None = None) -> Airframe:
    """The autopilot's NOMINAL airframe (default: the bundled nominal_airframe.yaml)."""
    return load_airframe(path if path is not None else config_path("autopilot", "nominal_airframe.yaml"))


@dataclass(frozen=True)
class VehicleSettings:
    controller: str
    estimator: str
    airframe: Airframe              # the autopilot's nominal model
    gains: object                   # the controller's frozen gains dataclass
    flight: FlightParams
    estimator_config: EstimatorConfig
    rate_hz: float = 250.0          # control steps per sim second
    autostart_at_s: float | None = None   # arm + start the mission at this sim time
    ftc: bool = False               # active fault tolerance (autopilot/fault_manager.py); off: monitor only
    healthy_gains: object = None    # the gains flown while every rotor is healthy (ftc); None = ``gains``
    severe_gains: object = None     # the gains flown after a severe peripheral loss (ftc); None = ``gains``
    recovered_gains: object = None  # the gains flown once a peripheral loss has settled (ftc); None = ``gains``
    spin_gains: object = None       # the relaxed-hover controller's (ftc; configs/controllers/spin.yaml)


def load_settings(controller: str = "at2fbc", estimator: str = "ekf", *, airframe: str | None = None,
                  gains: str | None = None, flight: str | None = None, estimator_config: str | None = None,
                  rate_hz: float = 250.0, autostart_at_s: float | None = None, ftc: bool = False,
                  healthy_gains: str | None = None) -> VehicleSettings:
    """Settings from the data files; ValueError/ConfigError (one line) for bad input."""
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}: expected one of {', '.join(CONTROLLERS)}")
    if estimator not in ESTIMATORS:
        raise ValueError(f"unknown estimator {estimator!r}: expected one of {', '.join(ESTIMATORS)}")
    if not (math.isfinite(rate_hz) and 10.0 <= rate_hz <= 2000.0):
        raise ValueError(f"--rate {rate_hz:g}: expected 10..2000 Hz")
    if autostart_at_s is not None and not (math.isfinite(autostart_at_s) and autostart_at_s >= 0.0):
        raise ValueError(f"--autostart-at {autostart_at_s:g}: expected a sim time >= 0 s")
    return VehicleSettings(
        controller=controller, estimator=estimator,
        airframe=load_nominal_airframe(airframe),
        gains=load_gains(controller, gains),
        flight=load_flight_params(flight),
        estimator_config=load_estimator_config(estimator_config),
        rate_hz=rate_hz, autostart_at_s=autostart_at_s, ftc=ftc,
        healthy_gains=_healthy_gains(controller, healthy_gains) if ftc else None,
        severe_gains=_bundled_gains(controller, "severe") if ftc else None,
        recovered_gains=_bundled_gains(controller, "recovered") if ftc else None,
        spin_gains=load_file(config_path("controllers", "spin.yaml"), SpinGains) if ftc else None)


def _healthy_gains(controller: str, path: str | None):
    """The fast gains of active FTC: ``path``, or the bundled <controller>_fast.yaml if there is one
    (at2fbc_fast.yaml), else None (the controller flies its one gain set)."""
    if path is not None:
        return load_gains(controller, path)
    return _bundled_gains(controller, "fast")


def _bundled_gains(controller: str, variant: str):
    """configs/controllers/<controller>_<variant>.yaml's gains if that file exists, else None."""
    bundled = config_path("controllers", f"{controller}_{variant}.yaml")
    return load_gains(controller, bundled) if bundled.is_file() else None
