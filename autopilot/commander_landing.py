"""The commander's land detector (pure): the vehicle's LandedState from thrust and speed.

Owns: ON_GROUND -> TAKEOFF when armed and the plan wants to fly; TAKEOFF -> IN_AIR
after climbing LNDMC_TKO_ALT; IN_AIR <-> LANDING while the plan is a landing
descent; any airborne state -> ON_GROUND when thrust < LNDMC_THR_FRAC x hover,
|v_z| < LNDMC_Z_VEL_MAX and |v_xy| < LNDMC_XY_VEL_MAX (only while the estimate is
valid) held LNDMC_TRIG_TIME. Sim seconds, NED, N.

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math

from autopilot.navigation import FlightParams
from autopilot.topics import LandedState, StateEstimate

_ON_GROUND, _TAKEOFF, _IN_AIR, _LANDING = (LandedState.ON_GROUND, LandedState.TAKEOFF,
                                           LandedState.IN_AIR, LandedState.LANDING)
_AIRBORNE = (_TAKEOFF, _IN_AIR, _LANDING)


class LandDetector:
    """update() returns (new state, text) on a transition, else None."""

    def __init__(self, params: FlightParams, hover_thrust_n: float):
        self._hover_n = hover_thrust_n
        self.set_params(params)
        self.state = _ON_GROUND
        self._candidate_since: float | None = None
        self._takeoff_alt0 = 0.0

    def set_params(self, params: FlightParams) -> None:
        self._params = params
        self._land_thrust_n = params.land_max_thrust_frac * self._hover_n

    @property
    def in_air(self) -> bool:
        return self.state in _AIRBORNE

    def _landed(self, t_s: float, est: StateEstimate, thrust_n: float) -> bool:
        """Touchdown conditions held LNDMC_TRIG_TIME. An invalid estimate's horizontal
        speed means nothing (dead-reckoning drift): then thrust and v_z decide alone."""
        p, v = self._params, est.v_W_m_s
        candidate = (thrust_n < self._land_thrust_n and abs(v[2]) < p.land_max_vz_m_s
                     and (not est.valid or math.hypot(v[0], v[1]) < p.land_max_vxy_m_s))
        if not candidate:
            self._candidate_since = None
        elif self._candidate_since is None:
            self._candidate_since = t_s
        return candidate and t_s - self._candidate_since >= p.land_trigger_time_s

    def update(self, t_s: float, est: StateEstimate, thrust_n: float, armed: bool,
               wants_to_fly: bool, descending: bool) -> tuple[LandedState, str] | None:
        landed = self._landed(t_s, est, thrust_n)
        alt_m = -est.p_W_m[2]
        state = self.state
        if state is _ON_GROUND:
            if armed and wants_to_fly:
                self._takeoff_alt0 = alt_m
                return self._to(_TAKEOFF, "Taking off")
        elif state is _TAKEOFF and armed:
            if alt_m - self._takeoff_alt0 > self._params.takeoff_clear_alt_m:
                return self._to(_IN_AIR, "Takeoff complete: in the air")
            if landed and not wants_to_fly:
                return self._to(_ON_GROUND, "Takeoff abandoned: on the ground")
        elif landed:
            return self._to(_ON_GROUND, "Touchdown: on the ground")
        elif armed:
            target = _LANDING if descending else _IN_AIR
            if target is not state:
                return self._to(target, "Landing" if descending else "In the air")
        return None

    def _to(self, state: LandedState, text: str) -> tuple[LandedState, str]:
        self.state, self._candidate_since = state, None
        return state, text
