"""The data passed between the autopilot's layers (PX4's "uORB topics" idea).

Owns: small records, one per kind of datum, with frame and unit in every field
name, never changed once built (by convention: a frozen dataclass's __init__
costs ~0.25 us a field, object.__setattr__ each, and several of these are built
every 4 ms step on the lockstep's critical path: frozen, they cost 5 % of the
sim's and the vehicle's instructions per step, counted with callgrind).
Vectors are tuples of floats (cheap to build and read at 250 Hz). World frame
NED, body frame FRD, Euler angles ZYX (roll phi, pitch theta, yaw psi), SI
units, time in integer microseconds of SIM time.

Flow: link -> SensorSample/GpsSample -> estimator -> StateEstimate;
navigator -> Reference; controller(StateEstimate, Reference) -> Wrench;
allocator(Wrench) -> MotorCommand -> link.

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from mqshared.flight_modes import MODES

Vec3 = tuple[float, float, float]


# The vehicle's modes, one member per row of the shared mode table (mqshared/flight_modes.py:
# PX4 mode, plan, arming rules); autopilot/link/modes.py maps them to MAVLink encodings.
FlightMode = Enum("FlightMode", [(m.name, m.name.lower()) for m in MODES], type=str, module=__name__)


class LandedState(str, Enum):
    """Mirrors MAV_LANDED_STATE for EXTENDED_SYS_STATE."""

    ON_GROUND = "on_ground"
    TAKEOFF = "takeoff"
    IN_AIR = "in_air"
    LANDING = "landing"


@dataclass(slots=True)
class SensorSample:
    """One HIL_SENSOR. ``*_fresh`` say which groups carry a new sample."""

    time_usec: int
    accel_B_m_s2: Vec3          # specific force, FRD
    gyro_B_rad_s: Vec3
    mag_B_gauss: Vec3
    abs_pressure_hpa: float
    pressure_alt_m: float
    temperature_degc: float
    imu_fresh: bool
    mag_fresh: bool
    baro_fresh: bool


@dataclass(slots=True)
class GpsSample:
    """One HIL_GPS, already in SI units."""

    time_usec: int
    lat_deg: float
    lon_deg: float
    alt_msl_m: float
    vel_N_m_s: Vec3             # (north, east, down)
    eph_m: float
    epv_m: float
    fix_type: int               # GPS_FIX_TYPE value (3 = 3D)
    satellites_visible: int


@dataclass(slots=True)
class GroundTruth:
    """One HIL_STATE_QUATERNION, in local NED relative to the home the sim reports."""

    time_usec: int
    q_WB: tuple[float, float, float, float]   # (w, x, y, z), body FRD to world NED
    omega_B_rad_s: Vec3
    lat_deg: float
    lon_deg: float
    alt_msl_m: float
    v_W_m_s: Vec3


@dataclass(slots=True)
class StateEstimate:
    """The vehicle state the controllers see (truth or estimated)."""

    time_usec: int
    p_W_m: Vec3
    v_W_m_s: Vec3
    q_WB: tuple[float, float, float, float]   # (w, x, y, z)
    euler_rad: Vec3                            # (phi, theta, psi), ZYX
    euler_rate_rad_s: Vec3                     # time derivatives of euler_rad
    omega_B_rad_s: Vec3
    valid: bool = True


@dataclass(slots=True)
class EstimatorHealth:
    """How good the navigation filter says it is (ESTIMATOR_STATUS, EKF_STATUS_REPORT).

    Test ratios are innovation^2 / (gate^2 S): above 1 the measurement was rejected.
    Accuracies are 1-sigma from the covariance; ``rejected`` counts per channel
    (autopilot.estimation.eskf.CHANNELS), ``resets`` all state resets so far.
    """

    time_usec: int
    attitude_ok: bool
    vel_horiz_ok: bool
    vel_vert_ok: bool
    pos_horiz_ok: bool
    pos_vert_ok: bool
    gps_glitch: bool
    baro_fault: bool
    mag_fault: bool
    vel_ratio: float
    pos_horiz_ratio: float
    pos_vert_ratio: float
    mag_ratio: float
    vel_variance: float          # m^2/s^2, trace of the velocity block
    pos_horiz_accuracy_m: float
    pos_vert_accuracy_m: float
    vel_accuracy_m_s: float
    yaw_accuracy_rad: float
    rejected: tuple[int, ...]
    resets: int


@dataclass(slots=True)
class Reference:
    """The navigator's setpoint: a point of a time-parameterised trajectory."""

    time_usec: int
    p_W_m: Vec3
    v_W_m_s: Vec3
    a_W_m_s2: Vec3
    yaw_rad: float
    yaw_rate_rad_s: float = 0.0
    yaw_acc_rad_s2: float = 0.0


@dataclass(slots=True)
class Wrench:
    """Virtual controls of Eq. (3): U1 thrust along -z_B, U2..U4 body torques (FRD)."""

    thrust_n: float        # U1
    roll_nm: float         # U2
    pitch_nm: float        # U3
    yaw_nm: float          # U4


@dataclass(slots=True)
class MotorCommand:
    """What goes into HIL_ACTUATOR_CONTROLS: W_cmd / W_max per motor 1..6 in [0, 1]."""

    time_usec: int
    normalized: tuple[float, float, float, float, float, float]
    armed: bool
