"""VehicleSnapshot: everything the telemetry builders read, in one record.

Owns: the contract between the vehicle wiring (which fills a snapshot once per
control step from its estimator, navigator, controller, commander and mission
server) and autopilot/link/telemetry.py (which turns it into messages). Frames:
world NED about ``origin``, body FRD, Euler ZYX; SI units; time in integer
microseconds of SIM time since the sim started (time_boot_ms = time_usec // 1000:
the vehicle "boots" with the sim clock). Optional fields are None while unknown;
the messages that need them are then not sent (never filled with made-up values).

Must not: open sockets, read clocks or print.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from autopilot.topics import EstimatorHealth, FlightMode, GpsSample, LandedState, Reference
from mqshared.geo import GeoOrigin
from mqshared.mavlink_ids import mavlink

Vec3 = tuple[float, float, float]
_ZERO3 = (0.0, 0.0, 0.0)


@dataclass(slots=True)
class VehicleSnapshot:
    """The vehicle as telemetry reports it at sim time ``time_usec``. Never changed once
    built; not frozen because the wiring builds one every control step and a frozen
    __init__ costs ~0.25 us a field (autopilot/topics.py)."""

    time_usec: int                               # sim time, us since sim start
    mode: FlightMode = FlightMode.HOLD           # current flight mode (HEARTBEAT, CURRENT_MODE)
    armed: bool = False
    landed_state: LandedState = LandedState.ON_GROUND
    hil_connected: bool = False                  # HIL_SENSOR arriving; False -> sensors/control unhealthy
    gps_fix: bool = False                        # a 3-D GPS fix is being fused
    gps: GpsSample | None = None                 # the last HIL_GPS as received (GPS_RAW_INT); None = none yet
    estimator_ok: bool = False                   # attitude and position estimates valid (AHRS health)
    # The EKF's health (ESTIMATOR_STATUS), as a call: only the messages that report it ask,
    # at 2 Hz, instead of every snapshot (~5 us each); None = not reported.
    estimator_health: Callable[[], EstimatorHealth | None] | None = None
    prearm_ok: bool = False                      # arming would be accepted now (PREARM_CHECK health)
    p_W_m: Vec3 = _ZERO3                         # estimated position, NED about origin, m
    v_W_m_s: Vec3 = _ZERO3                       # estimated velocity, NED, m/s
    euler_rad: Vec3 = _ZERO3                     # estimated (phi, theta, psi), ZYX, rad
    omega_B_rad_s: Vec3 = _ZERO3                 # estimated body rates (p, q, r), FRD, rad/s
    origin: GeoOrigin | None = None              # geodetic point of NED (0, 0, 0); None until known
    home_p_W_m: Vec3 | None = None               # home, NED about origin, m; None until set
    reference: Reference | None = None           # navigator setpoint (POSITION_TARGET_LOCAL_NED)
    att_ref_euler_rad: Vec3 | None = None        # controller's attitude reference (ATTITUDE_TARGET)
    att_ref_rate_B_rad_s: Vec3 | None = None     # body-rate reference, FRD; None = not produced
    thrust_ref_norm: float | None = None         # collective thrust U1 / U1_max in [0, 1]
    motors_normalized: tuple[float, ...] = (0.0,) * 6   # W_cmd / W_max for motors 1..6, [0, 1]
    mission_seq: int = 0                         # MissionServer.current_seq
    mission_total: int = 0                       # len(MissionServer.mission)
    mission_state: int = mavlink.MISSION_STATE_NO_MISSION   # MISSION_STATE, from the navigator
    load_permille: int = 0                       # control-loop time used / period x 1000 (0 = not measured)
    motors_ok: bool = True                       # no rotor degraded or lost (FDI; SYS_STATUS MOTOR_OUTPUTS health)
