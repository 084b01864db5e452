"""The IMU's clock as both navigation filters step on it.

Owns: the rule for one sensor sample's time step - sim time going back means a new plant
(the estimator resets), a repeated or first sample has no step, and a step is capped at
``max_dt_s`` (a gap must not be integrated as one long step). Times in integer microseconds.
Must not: import pymavlink, sockets or clocks, read files, or print.
"""
from __future__ import annotations


def imu_step(last_usec: int | None, t_usec: int, max_dt_s: float) -> tuple[bool, float | None]:
    """(went_back, dt_s) of a sample at ``t_usec`` after one at ``last_usec`` (None: none yet).
    ``went_back``: the caller resets first; ``dt_s`` None: nothing to integrate this sample."""
    if last_usec is not None and t_usec < last_usec:
        return True, None
    if last_usec is None or t_usec == last_usec:
        return False, None
    return False, min((t_usec - last_usec) * 1e-6, max_dt_s)
