"""The commander's GCS-loss failsafe (pure): when the link to the ground counts as lost,
and which mode NAV_DLL_ACT asks for then.

Owns: the wall-clock watch of GCS messages (a person is on the other side, so wall
seconds, never sim time): lost after COM_DL_LOSS_T s without one, once a GCS has
been seen; acting once per loss. NAV_DLL_ACT: 0 report only, 1 HOLD, 2 RTL, 3 LAND;
the action never replaces LAND, and replaces RTL only with LAND.

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from autopilot.topics import FlightMode

_DLL_MODES = {1: FlightMode.HOLD, 2: FlightMode.RTL, 3: FlightMode.LAND}


def dll_target(action: int, mode: FlightMode) -> FlightMode | None:
    """The mode NAV_DLL_ACT ``action`` switches to from ``mode``; None: stay."""
    target = _DLL_MODES.get(action)
    if target is None or mode is FlightMode.LAND or target is mode:
        return None
    if mode is FlightMode.RTL and target is not FlightMode.LAND:
        return None
    return target


class GcsWatch:
    """Whether the GCS link is lost, and whether this loss has been acted on."""

    def __init__(self):
        self._last_wall_s: float | None = None
        self.lost = self._acted = False

    def heard(self, now_wall_s: float) -> bool:
        """A GCS message arrived; True if it ends a loss."""
        self._last_wall_s = now_wall_s
        regained, self.lost, self._acted = self.lost, False, False
        return regained

    def update(self, now_wall_s: float, timeout_s: float) -> bool:
        """True the first step the link counts as lost."""
        if self._last_wall_s is None or now_wall_s - self._last_wall_s <= timeout_s or self.lost:
            return False
        self.lost = True
        return True

    def take_action(self) -> bool:
        """True once per loss, while lost: the caller may act now (armed in the air)."""
        if not self.lost or self._acted:
            return False
        self._acted = True
        return True
