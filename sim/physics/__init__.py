"""The plant's physics: rotor forces, the rigid-body and paper models, ground contact.

Start here: ``make_plant(model, airframe, dt_s)`` returns a Plant; ``hover_speeds``
gives a documented equilibrium; ``effectiveness_matrix`` is Eq. (5).
Pure: no pymavlink, sockets, clocks or printing below this package.
"""
from sim.physics.models import MODELS, make_plant
from sim.physics.plant import Plant, PlantTruth
from sim.physics.rotors import (
    SPIN_SIGN_PAPER,
    SPIN_SIGN_PHYSICAL,
    effectiveness_matrix,
    hover_speeds,
)

__all__ = [
    "MODELS", "Plant", "PlantTruth", "make_plant", "hover_speeds", "effectiveness_matrix",
    "SPIN_SIGN_PAPER", "SPIN_SIGN_PHYSICAL",
]
