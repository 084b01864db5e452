"""The simulator's settings (configs/sim/*.yaml), loaded strictly into frozen dataclasses.

Owns: rates, the HIL wall-time limit, crash speed, seed, home, initial pose and
the sensor models' noise/bias/rates, plus the consistency checks between them
(the HIL period must be a whole number of physics steps of whole microseconds).

Units: SI, suffixed on every key; rates in Hz of sim time.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from mqshared.strict_yaml import ConfigError, load_file


def _nonneg():
    return field(metadata={"min": 0.0})


def _rate():
    return field(metadata={"min": 0.1, "max": 10000.0})


@dataclass(frozen=True)
class Home:
    lat_deg: float = field(metadata={"min": -90.0, "max": 90.0})
    lon_deg: float = field(metadata={"min": -180.0, "max": 180.0})
    alt_m: float = field(metadata={"min": -500.0, "max": 9000.0})     # MSL


@dataclass(frozen=True)
class InitialPose:
    position_ned_m: tuple[float, float, float] = field(metadata={"min": -1e4, "max": 1e4})  # z <= 0 (NED)
    yaw_rad: float = field(metadata={"min": -2 * math.pi, "max": 2 * math.pi})


@dataclass(frozen=True)
class AccelConfig:
    noise_m_s2: float = _nonneg()                    # 1-sigma white noise per axis
    bias_range_m_s2: float = _nonneg()               # bias ~ U(-range, range), drawn once per run
    bias_m_s2: tuple[float, float, float] | None = None   # fixed bias instead of a drawn one


@dataclass(frozen=True)
class GyroConfig:
    noise_rad_s: float = _nonneg()
    bias_range_rad_s: float = _nonneg()
    bias_rad_s: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class MagConfig:
    rate_hz: float = _rate()
    field_ned_gauss: tuple[float, float, float] = field(metadata={"min": -10.0, "max": 10.0})  # Earth field, NED
    noise_gauss: float = _nonneg()
    bias_range_gauss: float = _nonneg()
    bias_gauss: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class BaroConfig:
    rate_hz: float = _rate()
    noise_hpa: float = _nonneg()
    bias_range_hpa: float = _nonneg()
    bias_hpa: float | None = None


@dataclass(frozen=True)
class GpsConfig:
    rate_hz: float = _rate()
    noise_horizontal_m: float = _nonneg()
    noise_vertical_m: float = _nonneg()
    noise_velocity_m_s: float = _nonneg()
    satellites_visible: int = field(metadata={"min": 0, "max": 254})


@dataclass(frozen=True)
class SensorsConfig:
    accel: AccelConfig
    gyro: GyroConfig
    mag: MagConfig
    baro: BaroConfig
    gps: GpsConfig


@dataclass(frozen=True)
class SimConfig:
    physics_rate_hz: float = _rate()
    hil_rate_hz: float = _rate()
    hil_timeout_s: float = field(metadata={"min": 0.01, "max": 60.0})   # wall time per wait
    crash_speed_m_s: float = field(metadata={"min": 0.01, "max": 1000.0})
    seed: int = field(metadata={"min": 0})
    home: Home
    initial: InitialPose
    sensors: SensorsConfig

    @property
    def physics_dt_usec(self) -> int:
        return round(1e6 / self.physics_rate_hz)

    @property
    def hil_period_usec(self) -> int:
        return round(1e6 / self.hil_rate_hz)

    @property
    def steps_per_period(self) -> int:
        return self.hil_period_usec // self.physics_dt_usec


def check_config(config: SimConfig, source: str) -> SimConfig:
    """Cross-field checks; ConfigError naming ``source`` and the key."""
    for key, rate in (("physics_rate_hz", config.physics_rate_hz), ("hil_rate_hz", config.hil_rate_hz)):
        if abs(1e6 / rate - round(1e6 / rate)) > 1e-6:
            raise ConfigError(f"{source}: {key}: {rate:g} Hz is not a whole number of microseconds per step")
    if config.hil_period_usec % config.physics_dt_usec:
        raise ConfigError(f"{source}: hil_rate_hz: {config.hil_rate_hz:g} Hz is not a whole number "
                          f"of physics steps at physics_rate_hz {config.physics_rate_hz:g}")
    for name in ("mag", "baro", "gps"):
        if getattr(config.sensors, name).rate_hz > config.hil_rate_hz:
            raise ConfigError(f"{source}: sensors.{name}.rate_hz: faster than hil_rate_hz {config.hil_rate_hz:g}")
    if config.initial.position_ned_m[2] > 0.0:
        raise ConfigError(f"{source}: initial.position_ned_m: z = {config.initial.position_ned_m[2]:g} "
                          "is below the ground (NED, z <= 0)")
    return config


def load_sim_config(path: str | Path) -> SimConfig:
    return check_config(load_file(path, SimConfig), str(path))
