"""Composition root of the sim: builds a Simulation from config files and overrides.

Owns: which bundled files are the defaults (mqshared/resources.py, not the cwd),
and wiring plant + sensors + schedule + initial pose + seed into a Simulation.
No sockets here (sim/link/hil.py), no argument parsing (sim/cli.py).
"""
from __future__ import annotations

import numpy as np

from mqshared.airframe import Airframe
from mqshared.resources import config_path
from sim.config import SimConfig
from sim.faults import FaultSchedule
from sim.physics import make_plant
from sim.physics.wind import Wind
from sim.sensors import SensorSuite
from sim.simulation import Simulation

DEFAULT_AIRFRAME = config_path("airframes", "modified_quadrotor.yaml")
DEFAULT_CONFIG = config_path("sim", "default.yaml")


def build_simulation(config: SimConfig, airframe: Airframe, model: str = "rigid",
                     schedule: FaultSchedule | None = None, seed: int | None = None, noise: bool = True,
                     init_pos_ned_m=None, init_yaw_rad: float | None = None,
                     fault_model: str = "rotor", wind: dict[str, float] | None = None) -> Simulation:
    """A ready Simulation at t = 0; None overrides fall back to ``config``.

    ``fault_model``: how a loss acts (sim/physics/rotors.py). ``wind``: sim parameter values
    to start with ({"SIM_WIND_SPD": 3.0, ...}); a refused value (out of range, wind on the
    paper model) is a ValueError. The turbulence draws from its own Generator, seeded from
    the same seed, so sensor noise is the same with and without it."""
    plant = make_plant(model, airframe, config.physics_dt_usec * 1e-6, config.crash_speed_m_s, fault_model)
    pos = tuple(config.initial.position_ned_m if init_pos_ned_m is None else init_pos_ned_m)
    yaw = config.initial.yaw_rad if init_yaw_rad is None else init_yaw_rad
    plant.reset(p_W_m=pos, yaw_rad=yaw)
    seed = config.seed if seed is None else seed
    rng = np.random.default_rng(seed)
    sensors = SensorSuite(config.sensors, config.home, rng, noise=noise)
    gusts = Wind(np.random.default_rng([seed, _WIND_STREAM]), config.hil_period_usec * 1e-6)
    sim = Simulation(plant, sensors, schedule or FaultSchedule(), config.physics_dt_usec,
                     config.steps_per_period, gusts if plant.supports_wind else None)
    for name, value in (wind or {}).items():
        reason = sim.params.set(name, value)
        if reason is not None:
            raise ValueError(reason)
    return sim


_WIND_STREAM = 0x57494E44          # "WIND": the turbulence's own stream of the seed
