"""The plant models by name: ``make_plant`` picks the rigid-body or the paper model.

Owns: MODELS and the choice between them. It sits above plant.py and the two models
(rigid.py, paper.py subclass plant.Plant), so that nothing imports in a cycle.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from mqshared.airframe import Airframe
from sim.physics.paper import PaperPlant
from sim.physics.plant import Plant
from sim.physics.rigid import RigidPlant

_KINDS = {"rigid": RigidPlant, "paper": PaperPlant}
MODELS = tuple(_KINDS)


def make_plant(model: str, airframe: Airframe, dt_s: float = 0.001,
               crash_speed_m_s: float = 3.0, fault_model: str = "rotor") -> Plant:
    """A plant of kind ``model`` ("rigid" or "paper") whose losses act as ``fault_model``
    (sim/physics/rotors.py FAULT_MODELS); ValueError otherwise."""
    if model not in _KINDS:
        raise ValueError(f"unknown plant model {model!r} (expected rigid or paper)")
    return _KINDS[model](airframe, dt_s, crash_speed_m_s, fault_model)
