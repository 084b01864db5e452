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
from sim.sensors import SensorSuite
from sim.simulation import Simulation

DEFAULT_AIRFRAME = config_path("airframes", "modified_quadrotor.yaml")
DEFAULT_CONFIG = config_path("sim", "default.yaml")


def build_simulation(config: SimConfig, airframe: Airframe, model: str = "rigid",
                     schedule: FaultSchedule | None = None, seed: int | None = None, noise: bool = True,
                     init_pos_ned_m=None, init_yaw_rad: float | None = None,
                     fault_model: str = "rotor") -> Simulation:
    """A ready Simulation at t = 0; None overrides fall back to ``config``."""
    plant = make_plant(model, airframe, config.physics_dt_usec * 1e-6, config.crash_speed_m_s, fault_model)
    pos = tuple(config.initial.position_ned_m if init_pos_ned_m is None else init_pos_ned_m)
    yaw = config.initial.yaw_rad if init_yaw_rad is None else init_yaw_rad
    plant.reset(p_W_m=pos, yaw_rad=yaw)
    rng = np.random.default_rng(config.seed if seed is None else seed)
    sensors = SensorSuite(config.sensors, config.home, rng, noise=noise)
    return Simulation(plant, sensors, schedule or FaultSchedule(), config.physics_dt_usec,
                      config.steps_per_period)
