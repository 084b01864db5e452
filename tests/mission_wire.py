"""Mission items as they arrive over MAVLink (float32 params and z), for tests that hand a mission
to the commander directly, and the in-process pair those tests fly it on. Not a test module."""
import dataclasses

import numpy as np

from autopilot.settings import load_settings
from autopilot.vehicle import Vehicle
from ground.missions_format import load_mission
from mqharness.lockstep import LockstepPair
from mqshared.airframe import load_airframe
from mqshared.mavlink_ids import mavlink
from mqshared.resources import config_path
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import load_sim_config


def wire_items(items):
    f32 = np.float32
    return tuple(dataclasses.replace(it, param1=float(f32(it.param1)), param2=float(f32(it.param2)),
                                     param3=float(f32(it.param3)), param4=float(f32(it.param4)),
                                     z=float(f32(it.z))) for it in items)


def mission_pair(schedule, mission: str, estimator: str, noise: bool, start_s: float, ftc: bool = True):
    """(sim, vehicle, LockstepPair, a robust parser for its ground frames): the rigid plant with the
    fault ``schedule`` (noise seed 1), AT2FBC on ``estimator``, autostart at ``start_s``, holding the
    mission configs/missions/``mission`` as it arrives over the wire."""
    sim = build_simulation(load_sim_config(DEFAULT_CONFIG), load_airframe(DEFAULT_AIRFRAME), "rigid",
                           schedule, 1, noise)
    vehicle = Vehicle(load_settings("at2fbc", estimator, autostart_at_s=start_s, ftc=ftc))
    assert vehicle.commander.set_mission(wire_items(load_mission(config_path("missions", mission)))).ok
    parser = mavlink.MAVLink(None)
    parser.robust_parsing = True
    return sim, vehicle, LockstepPair(sim, vehicle), parser
