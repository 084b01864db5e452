"""Outbound telemetry: one small builder per message, from a VehicleSnapshot.

Owns: how each streamed message is filled (common.xml field definitions and
units: degE7, mm, cm/s, cdeg, time_boot_ms), HEARTBEAT's identity (six rotors:
MAV_TYPE_HEXAROTOR; MAV_AUTOPILOT_GENERIC with PX4-layout custom modes, see
autopilot/link/modes.py), SYS_STATUS sensor bits, and AUTOPILOT_VERSION's
capability bits. A builder returns None when the snapshot lacks what the
message needs (no geodetic origin yet, no reference while idle): nothing is
sent rather than invented values. The sim models no battery, so BATTERY_STATUS
and SYS_STATUS say "unknown" with the spec's invalid values.
ESTIMATOR_STATUS and EKF_STATUS_REPORT come from the navigation filter's health
(EstimatorHealth; absent for the complementary and truth estimators). EKF_STATUS_REPORT
is ArduPilot's (ardupilotmega.xml, which MAVProxy and ArduPilot ground tools read), not in
our ``development`` dialect: its class comes from pymavlink's ardupilotmega module and
it is streamed only on request (SET_MESSAGE_INTERVAL / REQUEST_MESSAGE, id 193).
The scheduler that decides when each builder runs is autopilot/link/streams.py.

Must not: open sockets, read clocks or print.
"""
from __future__ import annotations

import math
from typing import Callable

from autopilot.link import modes
from autopilot.link.missions import mission_current_message
from autopilot.link.snapshot import VehicleSnapshot
from autopilot.topics import FlightMode, LandedState
from mqshared.mavlink_ids import MAVLINK_VERSION, mavlink
from mqshared.rotations import quat_from_euler
from pymavlink.dialects.v20 import ardupilotmega as apm

UINT16_MAX, INT16_MAX, INT16_MIN = 0xFFFF, 0x7FFF, -0x8000
PWM_MIN_US, PWM_SPAN_US = 1000, 1000   # SERVO_OUTPUT_RAW: W/W_max 0..1 -> 1000..2000 us
N_MOTORS = 6
CAPABILITIES = (mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
                | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST)
_SENSORS = (mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
            | mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG | mavlink.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE)
_CONTROL = (mavlink.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
            | mavlink.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
            | mavlink.MAV_SYS_STATUS_SENSOR_YAW_POSITION | mavlink.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
            | mavlink.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL | mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS)
_GPS, _AHRS, _PREARM = (mavlink.MAV_SYS_STATUS_SENSOR_GPS, mavlink.MAV_SYS_STATUS_AHRS,
                        mavlink.MAV_SYS_STATUS_PREARM_CHECK)
# No geofence: the bit is neither present nor enabled, but healthy ("not breached"), as
# ArduPilot reports it. MAVProxy's fence module prints "fence breach" when it is 0.
_FENCE_OK = mavlink.MAV_SYS_STATUS_GEOFENCE
_LANDED = {
    LandedState.ON_GROUND: mavlink.MAV_LANDED_STATE_ON_GROUND,
    LandedState.TAKEOFF: mavlink.MAV_LANDED_STATE_TAKEOFF,
    LandedState.IN_AIR: mavlink.MAV_LANDED_STATE_IN_AIR,
    LandedState.LANDING: mavlink.MAV_LANDED_STATE_LANDING,
}


def _ms(s: VehicleSnapshot) -> int:
    return (s.time_usec // 1000) & 0xFFFFFFFF          # time_boot_ms is uint32


def _clamp(value: float, lo: int, hi: int) -> int:
    return max(lo, min(hi, round(value)))


def heartbeat(s: VehicleSnapshot):
    status = mavlink.MAV_STATE_ACTIVE if s.armed else mavlink.MAV_STATE_STANDBY
    return mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_HEXAROTOR, mavlink.MAV_AUTOPILOT_GENERIC,
                                             modes.base_mode(s.armed), modes.custom_mode(s.mode),
                                             status, MAVLINK_VERSION)


def sys_status(s: VehicleSnapshot):
    present = _SENSORS | _GPS | _CONTROL | _AHRS | _PREARM
    enabled = _SENSORS | _GPS | _AHRS | _PREARM | (_CONTROL if s.armed else 0)
    health = ((_SENSORS | _CONTROL if s.hil_connected else 0) | (_GPS if s.hil_connected and s.gps_fix else 0)
              | (_AHRS if s.estimator_ok else 0) | (_PREARM if s.prearm_ok else 0) | _FENCE_OK)
    if not s.motors_ok:                 # a rotor degraded or lost (autopilot/fault_manager.py)
        health &= ~mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    # voltage UINT16_MAX, current -1, remaining -1: "not sent by autopilot" (no battery model)
    return mavlink.MAVLink_sys_status_message(present, enabled, health, _clamp(s.load_permille, 0, 1000),
                                              UINT16_MAX, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0, 0)


def attitude(s: VehicleSnapshot):
    return mavlink.MAVLink_attitude_message(_ms(s), *s.euler_rad, *s.omega_B_rad_s)


def local_position_ned(s: VehicleSnapshot):
    return mavlink.MAVLink_local_position_ned_message(_ms(s), *s.p_W_m, *s.v_W_m_s)


def global_position_int(s: VehicleSnapshot):
    if s.origin is None:
        return None
    lat, lon, alt_m = s.origin.to_geodetic(*s.p_W_m)
    home_d_m = s.home_p_W_m[2] if s.home_p_W_m is not None else 0.0
    vx, vy, vz = (_clamp(v * 100.0, INT16_MIN, INT16_MAX) for v in s.v_W_m_s)
    hdg_cdeg = round(math.degrees(s.euler_rad[2]) % 360.0 * 100.0) % 36000
    return mavlink.MAVLink_global_position_int_message(
        _ms(s), round(lat * 1e7), round(lon * 1e7), round(alt_m * 1000.0),
        round((home_d_m - s.p_W_m[2]) * 1000.0), vx, vy, vz, hdg_cdeg)


def gps_raw_int(s: VehicleSnapshot):
    """The last HIL_GPS as the GPS reported it (MAVSDK gps_info, QGC's GPS indicator)."""
    g = s.gps
    if g is None:
        return None
    vn, ve, _vd = g.vel_N_m_s
    cog_cdeg = round(math.degrees(math.atan2(ve, vn)) % 360.0 * 100.0) % 36000
    # eph/epv: HIL_GPS and GPS_RAW_INT carry the same field; h_acc/v_acc in mm from it
    return mavlink.MAVLink_gps_raw_int_message(
        g.time_usec, g.fix_type, round(g.lat_deg * 1e7), round(g.lon_deg * 1e7), round(g.alt_msl_m * 1000.0),
        _clamp(g.eph_m * 100.0, 0, UINT16_MAX), _clamp(g.epv_m * 100.0, 0, UINT16_MAX),
        _clamp(math.hypot(vn, ve) * 100.0, 0, UINT16_MAX - 1), cog_cdeg, g.satellites_visible,
        0, _clamp(g.eph_m * 1000.0, 0, 2**32 - 1), _clamp(g.epv_m * 1000.0, 0, 2**32 - 1), 0, 0, 0)


# The estimator's health (autopilot/estimation: EstimatorHealth) as each message's flag bits:
# (health field, the bits it sets when true).
_ESTIMATOR_FLAGS = (
    ("attitude_ok", mavlink.ESTIMATOR_ATTITUDE),
    ("vel_horiz_ok", mavlink.ESTIMATOR_VELOCITY_HORIZ),
    ("vel_vert_ok", mavlink.ESTIMATOR_VELOCITY_VERT),
    ("pos_horiz_ok", mavlink.ESTIMATOR_POS_HORIZ_REL | mavlink.ESTIMATOR_POS_HORIZ_ABS
     | mavlink.ESTIMATOR_PRED_POS_HORIZ_REL | mavlink.ESTIMATOR_PRED_POS_HORIZ_ABS),
    ("pos_vert_ok", mavlink.ESTIMATOR_POS_VERT_ABS),
    ("gps_glitch", mavlink.ESTIMATOR_GPS_GLITCH),
)
_EKF_STATUS_FLAGS = (
    ("attitude_ok", apm.EKF_ATTITUDE),
    ("vel_horiz_ok", apm.EKF_VELOCITY_HORIZ),
    ("vel_vert_ok", apm.EKF_VELOCITY_VERT),
    ("pos_horiz_ok", apm.EKF_POS_HORIZ_REL | apm.EKF_POS_HORIZ_ABS | apm.EKF_PRED_POS_HORIZ_REL
     | apm.EKF_PRED_POS_HORIZ_ABS),
    ("pos_vert_ok", apm.EKF_POS_VERT_ABS),
    ("gps_glitch", apm.EKF_GPS_GLITCHING),
)


def _health_flags(h, table) -> int:
    flags = 0
    for field_name, bits in table:
        if getattr(h, field_name):
            flags |= bits
    return flags


def _estimator_health(s: VehicleSnapshot):
    return s.estimator_health() if s.estimator_health is not None else None


def estimator_status(s: VehicleSnapshot):
    """Test ratios (> 1: the measurement was rejected) and 1-sigma accuracies of the EKF."""
    h = _estimator_health(s)
    if h is None:
        return None
    flags = _health_flags(h, _ESTIMATOR_FLAGS)
    # hagl and tas ratios: no range finder, no airspeed sensor (0 = nothing tested).
    return mavlink.MAVLink_estimator_status_message(
        h.time_usec, flags, h.vel_ratio, h.pos_horiz_ratio, h.pos_vert_ratio, h.mag_ratio, 0.0, 0.0,
        h.pos_horiz_accuracy_m, h.pos_vert_accuracy_m)


def ekf_status_report(s: VehicleSnapshot):
    """ArduPilot's EKF_STATUS_REPORT: its "variances" are sqrt(test ratio), 1 = at the gate."""
    h = _estimator_health(s)
    if h is None:
        return None
    flags = _health_flags(h, _EKF_STATUS_FLAGS)
    return apm.MAVLink_ekf_status_report_message(
        flags, math.sqrt(h.vel_ratio), math.sqrt(h.pos_horiz_ratio), math.sqrt(h.pos_vert_ratio),
        math.sqrt(h.mag_ratio), 0.0, 0.0)


def extended_sys_state(s: VehicleSnapshot):
    return mavlink.MAVLink_extended_sys_state_message(mavlink.MAV_VTOL_STATE_UNDEFINED,
                                                      _LANDED[s.landed_state])


def home_position(s: VehicleSnapshot):
    if s.origin is None or s.home_p_W_m is None:
        return None
    lat, lon, alt_m = s.origin.to_geodetic(*s.home_p_W_m)
    lat_e7, lon_e7, alt_mm = round(lat * 1e7), round(lon * 1e7), round(alt_m * 1000.0)
    # x, y, z: the local position of the point sent (degE7 is ~1 cm), so a ground tool can
    # place the local frame's origin exactly (ground/report.py's estimate error does).
    x, y, z = s.origin.to_ned(lat_e7 * 1e-7, lon_e7 * 1e-7, alt_mm * 1e-3)
    return mavlink.MAVLink_home_position_message(
        lat_e7, lon_e7, alt_mm, x, y, z, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0, s.time_usec)


def battery_status(s: VehicleSnapshot):
    return mavlink.MAVLink_battery_status_message(
        0, mavlink.MAV_BATTERY_FUNCTION_UNKNOWN, mavlink.MAV_BATTERY_TYPE_UNKNOWN, INT16_MAX,
        [UINT16_MAX] * 10, -1, -1, -1, -1, 0, mavlink.MAV_BATTERY_CHARGE_STATE_UNDEFINED,
        [0] * 4, mavlink.MAV_BATTERY_MODE_UNKNOWN, 0)


def servo_output_raw(s: VehicleSnapshot):
    # W/W_max clipped to [0, 1] (NaN -> 0), then 1000..2000 us; conditional expressions
    # instead of min/max/_clamp calls (4 us less at 50 Hz, the same integers)
    pwm = [PWM_MIN_US + round(PWM_SPAN_US * (1.0 if u >= 1.0 else u if u > 0.0 else 0.0))
           for u in s.motors_normalized[:N_MOTORS]]
    pwm += [0] * (16 - len(pwm))                       # 0 = channel not used
    return mavlink.MAVLink_servo_output_raw_message(s.time_usec & 0xFFFFFFFF, 0, *pwm)


def mission_current(s: VehicleSnapshot):
    # mission_mode: 1 in mission mode, 2 suspended (a mission exists, other mode), 0 unknown
    in_mission = 1 if s.mode is FlightMode.MISSION else 2 if s.mission_total else 0
    return mission_current_message(s.mission_seq, s.mission_total, s.mission_state, in_mission)


def position_target_local_ned(s: VehicleSnapshot):
    r = s.reference
    if r is None:
        return None
    # type_mask 0: position, velocity, acceleration (not force), yaw and yaw rate all valid
    return mavlink.MAVLink_position_target_local_ned_message(
        _ms(s), mavlink.MAV_FRAME_LOCAL_NED, 0, *r.p_W_m, *r.v_W_m_s, *r.a_W_m_s2,
        r.yaw_rad, r.yaw_rate_rad_s)


def attitude_target(s: VehicleSnapshot):
    if s.att_ref_euler_rad is None:
        return None
    mask = 0
    rates = s.att_ref_rate_B_rad_s
    if rates is None:
        rates = (0.0, 0.0, 0.0)
        mask |= (mavlink.ATTITUDE_TARGET_TYPEMASK_BODY_ROLL_RATE_IGNORE
                 | mavlink.ATTITUDE_TARGET_TYPEMASK_BODY_PITCH_RATE_IGNORE
                 | mavlink.ATTITUDE_TARGET_TYPEMASK_BODY_YAW_RATE_IGNORE)
    thrust = s.thrust_ref_norm
    if thrust is None:
        thrust = 0.0
        mask |= mavlink.ATTITUDE_TARGET_TYPEMASK_THROTTLE_IGNORE
    q = quat_from_euler(*s.att_ref_euler_rad)
    return mavlink.MAVLink_attitude_target_message(_ms(s), mask, list(q), *rates, thrust)


def current_mode(s: VehicleSnapshot):
    # The commander keeps no "last commanded" mode apart from the current one: intended 0 = unknown.
    return modes.current_mode_message(s.mode)


def autopilot_version(sw_version: tuple[int, int, int] = (0, 1, 0), custom_version: bytes = b""):
    """AUTOPILOT_VERSION: capability bits (MAVSDK refuses missions without
    MISSION_INT; QGC assumes only MAVLINK2 if this is missing) and the version
    as major.minor.patch + FIRMWARE_VERSION_TYPE_DEV in the low byte."""
    major, minor, patch = sw_version
    version = (major << 24) | (minor << 16) | (patch << 8) | mavlink.FIRMWARE_VERSION_TYPE_DEV
    custom = list(custom_version[:8].ljust(8, b"\x00"))
    return mavlink.MAVLink_autopilot_version_message(CAPABILITIES, version, 0, 0, 0, custom,
                                                     [0] * 8, [0] * 8, 0, 0, 0, [0] * 18)


BUILDERS: dict[int, Callable[[VehicleSnapshot], object]] = {
    mavlink.MAVLINK_MSG_ID_HEARTBEAT: heartbeat,
    mavlink.MAVLINK_MSG_ID_SYS_STATUS: sys_status,
    mavlink.MAVLINK_MSG_ID_ATTITUDE: attitude,
    mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED: local_position_ned,
    mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: global_position_int,
    mavlink.MAVLINK_MSG_ID_GPS_RAW_INT: gps_raw_int,
    mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: extended_sys_state,
    mavlink.MAVLINK_MSG_ID_HOME_POSITION: home_position,
    mavlink.MAVLINK_MSG_ID_BATTERY_STATUS: battery_status,
    mavlink.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW: servo_output_raw,
    mavlink.MAVLINK_MSG_ID_MISSION_CURRENT: mission_current,
    mavlink.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED: position_target_local_ned,
    mavlink.MAVLINK_MSG_ID_ATTITUDE_TARGET: attitude_target,
    mavlink.MAVLINK_MSG_ID_CURRENT_MODE: current_mode,
    mavlink.MAVLINK_MSG_ID_ESTIMATOR_STATUS: estimator_status,
    apm.MAVLINK_MSG_ID_EKF_STATUS_REPORT: ekf_status_report,
}


def build(msg_id: int, snapshot: VehicleSnapshot):
    """The message ``msg_id`` for ``snapshot``, or None if it cannot be built now."""
    return BUILDERS[msg_id](snapshot)
