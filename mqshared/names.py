"""Shared names: one source for the words every program, runner and report uses.

Owns: the tracking-error axes and their IAE units, the position-estimate error axes, the controllers in one order
(the paper's Table 3 order, PID last), the paper's Task 1 fault set and the sim's per-motor fault parameter
names (motors 1..6, mqshared/airframe.py N_ROTORS).
Must not: import a program package or do I/O (pure data).
"""
from __future__ import annotations

import re

AXES = ("x", "y", "z", "phi", "theta", "psi")
# IAE units per axis (the error's unit times seconds).
UNITS = {"x": "m s", "y": "m s", "z": "m s", "phi": "rad s", "theta": "rad s", "psi": "rad s"}
HORIZONTAL_AXES = ("x", "y")
# The position estimate's error axes (NED; its IAE is in m s), report.json estimate_error_iae.
ESTIMATE_AXES = ("north", "east", "down")

CONTROLLERS = ("at2fbc", "gfdtsmc", "ibsmc", "bc", "pid")

# DESIGN 6, Task 1: (seconds after the mission start, motor 1..6, beta = loss 0..1).
TASK1_FAULTS = ((15.0, 1, 0.95), (15.0, 2, 0.95), (15.0, 5, 0.5))


def motor_loss_param(motor: int) -> str:
    """The sim's parameter holding motor ``motor``'s loss now (beta, 0 healthy .. 1 lost)."""
    return f"SIM_MOT{motor}_LOSS"


def motor_timed_loss_param(motor: int) -> str:
    """The loss the sim applies to ``motor`` at SIM_MOTn_AT_S."""
    return f"SIM_MOT{motor}_TLOSS"


def motor_loss_time_param(motor: int) -> str:
    """The sim time (s) at which SIM_MOTn_TLOSS is applied (negative = none)."""
    return f"SIM_MOT{motor}_AT_S"


# Matches motor_loss_param names; group 1 is the motor number.
MOTOR_LOSS_PARAM = re.compile(r"^SIM_MOT([1-6])_LOSS$")


def motor_eff_name(motor: int) -> str:
    """The vehicle's NAMED_VALUE_FLOAT carrying its estimate k_i = 1 - beta_i of ``motor``."""
    return f"MOT{motor}_EFF"


# Matches motor_eff_name names; group 1 is the motor number.
MOTOR_EFF_NAME = re.compile(r"^MOT([1-6])_EFF$")
