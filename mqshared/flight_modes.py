"""The one table of the vehicle's flight modes, read by the autopilot and the ground.

Owns: each mode's name, its PX4 custom mode (main, sub; mqshared/px4_modes.py),
its MAV_STANDARD_MODE (by name, resolved by the link), what the commander flies
in it (Plan), its arming and entry rules, and whether a GCS may select it.
Everything else derives from MODES: autopilot FlightMode, the commander's plans
and refusals, the MAVLink encodings, ground mode names and the CLI's choices.

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from mqshared import px4_modes as px4


class Plan(str, Enum):
    """What the commander flies in a mode (autopilot/navigation builds the steps)."""

    HOLD = "hold"            # hold where the mode began (on the ground: idle)
    TAKEOFF = "takeoff"      # climb to the takeoff altitude at this xy, then hold
    MISSION = "mission"      # fly the mission from the current item
    LAND = "land"            # descend here, disarm after touchdown
    RTL = "rtl"              # climb to RTL_RETURN_ALT, fly home, land


@dataclass(frozen=True)
class ModeSpec:
    """One flight mode. ``standard`` names MAV_STANDARD_MODE_<standard> (None: non-standard)."""

    name: str                # FlightMode member, AVAILABLE_MODES.mode_name, CLI choice
    px4_main: int
    px4_sub: int
    standard: str | None
    plan: Plan
    summary: str             # one line for people (CLI help, docs)
    gcs_selectable: bool     # DO_SET_MODE / DO_SET_STANDARD_MODE may ask for it
    armable: bool            # arming is allowed while in it
    needs_mission: bool      # selecting it, or arming in it, needs a flyable mission
    airborne_only: bool      # selecting it while armed on the ground is refused

    @property
    def custom_mode(self) -> int:
        """HEARTBEAT.custom_mode (PX4 layout)."""
        return px4.encode(self.px4_main, self.px4_sub)


def _mode(name, sub, standard, plan, summary, *, armable=True, needs_mission=False,
          airborne_only=False, gcs_selectable=True) -> ModeSpec:
    return ModeSpec(name, px4.MAIN_AUTO, sub, standard, plan, summary, gcs_selectable, armable,
                    needs_mission, airborne_only)


# Order is the AVAILABLE_MODES index (1-based). POSITION_HOLD is the standard mode
# closest to our hold (position and altitude held; we have no sticks).
MODES: tuple[ModeSpec, ...] = (
    _mode("HOLD", px4.SUB_LOITER, "POSITION_HOLD", Plan.HOLD, "hold position (on the ground: idle)"),
    _mode("TAKEOFF", px4.SUB_TAKEOFF, "TAKEOFF", Plan.TAKEOFF, "climb to the takeoff altitude, hold"),
    _mode("MISSION", px4.SUB_MISSION, "MISSION", Plan.MISSION, "fly the uploaded mission",
          needs_mission=True),
    _mode("LAND", px4.SUB_LAND, "LAND", Plan.LAND, "descend here and disarm on touchdown",
          armable=False),
    _mode("RTL", px4.SUB_RTL, "SAFE_RECOVERY", Plan.RTL, "climb, fly home, land",
          armable=False, airborne_only=True),
    # Reported, never entered by the commander: the fault manager's relaxed hover (issue 11) while
    # the commander holds or flies its mission (its own plan goes on, yaw references ignored);
    # LAND and RTL show as themselves while spinning.
    _mode("SPIN", px4.SUB_SPIN, None, Plan.HOLD, "relaxed hover after a rotor loss: spinning, yaw given up",
          armable=False, gcs_selectable=False),
)


def check_table(modes: tuple[ModeSpec, ...]) -> tuple[ModeSpec, ...]:
    """``modes`` if names, PX4 modes and standard modes are each unique, else ValueError."""
    for what, keys in (("name", [m.name for m in modes]),
                       ("PX4 mode", [(m.px4_main, m.px4_sub) for m in modes]),
                       ("standard mode", [m.standard for m in modes if m.standard is not None])):
        if len(set(keys)) != len(keys):
            raise ValueError(f"flight mode table: a {what} appears twice in {keys}")
    return modes


def selectable_names(modes: tuple[ModeSpec, ...]) -> tuple[str, ...]:
    """The modes a GCS may select, in table order."""
    return tuple(m.name for m in modes if m.gcs_selectable)


check_table(MODES)
