"""Navigation: missions and modes to time-parameterised references (pure).

Owns nothing itself; re-exports the package's public names. See navigator.py
for the timing rules, steps.py for how mission items and modes become steps,
flight_params.py for the parameters.

Must not: import pymavlink, sockets or clocks, or print.
"""
from autopilot.navigation.flight_params import FlightParams
from autopilot.navigation.navigator import Navigator, Speeds
from autopilot.navigation.steps import (
    MissionError,
    Step,
    StepKind,
    check_speed,
    is_home_marker,
    item_ned,
    land_steps,
    mission_steps,
    rtl_steps,
    takeoff_steps,
)

__all__ = [
    "FlightParams", "Navigator", "Speeds",
    "MissionError", "Step", "StepKind", "check_speed", "is_home_marker", "item_ned",
    "land_steps", "mission_steps", "rtl_steps", "takeoff_steps",
]
