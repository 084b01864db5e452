"""Tuning of the sensor estimator (configs/autopilot/estimator.yaml, loaded by autopilot/settings.py).

Owns: the frozen EstimatorConfig. Fields whose metadata carries "param" are
runtime-tunable (mqshared.params.specs_from_dataclass makes EKF_* MAVLink
parameters of them; Estimator.configure applies a changed copy without a reset);
the others shape initialisation and are read once.

Units are in the key names; noise densities are per sqrt(Hz) so the tuning does
not depend on the IMU rate.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from dataclasses import dataclass, field


def _p(param: str, lo: float, hi: float, unit: str, doc: str):
    return field(metadata={"param": param, "min": lo, "max": hi, "unit": unit, "doc": doc})


def _c(lo: float, hi: float):
    return field(metadata={"min": lo, "max": hi})


@dataclass(frozen=True)
class EstimatorConfig:
    """See configs/autopilot/estimator.yaml for the reasons behind each value."""

    gravity_m_s2: float = _c(9.0, 10.5)
    init_time_s: float = _c(0.1, 10.0)
    origin_fixes: int = _c(1, 600)
    gps_min_fix_type: int = _c(2, 6)
    gps_aid_max_gap_s: float = _c(0.05, 2.0)
    init_pos_sigma_m: float = _c(0.01, 100.0)
    init_vel_sigma_m_s: float = _c(0.01, 10.0)
    init_accel_bias_sigma_m_s2: float = _c(0.0, 2.0)
    att_kp_tilt: float = _p("EKF_ATT_KP_TILT", 0.0, 10.0, "1/s",
                            "attitude filter tilt correction gain")
    att_kp_yaw: float = _p("EKF_ATT_KP_YAW", 0.0, 10.0, "1/s",
                           "attitude filter heading (magnetometer) correction gain")
    att_ki_bias: float = _p("EKF_ATT_KI", 0.0, 1.0, "1/s^2",
                            "gyro bias estimation gain (0 = bias frozen)")
    att_bias_err_max_deg: float = _p("EKF_ATT_KI_ERR", 0.1, 45.0, "deg",
                                     "learn the gyro bias only while the error is below this")
    att_accel_gate: float = _p("EKF_ACC_GATE", 0.0, 1.0, "",
                               "use gravity for tilt only while | |f| - g | < gate * g (no GPS)")
    att_gps_coast_s: float = _p("EKF_ATT_COAST", 0.0, 120.0, "s",
                                "after a GPS loss, gyro-only tilt this long before using gravity")
    att_converged_deg: float = _p("EKF_ATT_CONV", 0.1, 45.0, "deg",
                                  "attitude counts as converged below this correction error")
    mag_declination_deg: float = _p("EKF_MAG_DECL", -180.0, 180.0, "deg",
                                    "magnetic declination (field heading east of north)")
    gyro_bias_max_rad_s: float = _p("EKF_GB_MAX", 0.0, 1.0, "rad/s",
                                    "limit of the estimated gyro bias per axis")
    accel_noise_m_s2_rthz: float = _p("EKF_ACC_NSD", 1e-4, 10.0, "m/s^2/rtHz",
                                      "process noise density of the world acceleration")
    accel_bias_rw_xy_m_s3_rthz: float = _p("EKF_ABIAS_RW_XY", 0.0, 1.0, "m/s^3/rtHz",
                                           "random walk of the horizontal world accel error")
    accel_bias_rw_z_m_s3_rthz: float = _p("EKF_ABIAS_RW_Z", 0.0, 1.0, "m/s^3/rtHz",
                                          "random walk of the vertical accel bias")
    gps_pos_h_sigma_m: float = _p("EKF_GPS_P_H", 0.01, 100.0, "m",
                                  "GPS horizontal position noise (1 sigma)")
    gps_pos_v_sigma_m: float = _p("EKF_GPS_P_V", 0.01, 100.0, "m",
                                  "GPS vertical position noise (1 sigma)")
    gps_vel_sigma_m_s: float = _p("EKF_GPS_VEL", 0.005, 10.0, "m/s",
                                  "GPS velocity noise (1 sigma)")
    baro_sigma_m: float = _p("EKF_BARO_NOISE", 0.005, 10.0, "m",
                             "baro altitude noise (1 sigma)")
    innov_gate_sigma: float = _p("EKF_GATE", 1.0, 100.0, "sigma",
                                 "reject a measurement whose innovation exceeds this")
    gate_reset_count: int = _p("EKF_GATE_RESET", 1, 1000, "",
                               "after this many rejections in a row, reset the axis to it")
    pos_valid_timeout_s: float = _p("EKF_POS_TOUT", 0.5, 600.0, "s",
                                    "estimate reported invalid after this long without GPS")
    # The error-state EKF (eskf.py); the keys above that it shares are named in its docstring.
    cov_period_s: float = _c(0.0, 0.1)
    init_tilt_sigma_deg: float = _c(0.01, 30.0)
    init_yaw_sigma_deg: float = _c(0.1, 180.0)
    accel_bias_prior_sigma_m_s2: float = _c(0.001, 2.0)
    gyro_noise_rad_s_rthz: float = _p("EKF_GYR_NOISE", 1e-6, 0.1, "rad/s/rtHz",
                                      "gyro white noise density")
    imu_accel_noise_m_s2_rthz: float = _p("EKF_ACC_NOISE", 1e-5, 1.0, "m/s^2/rtHz",
                                          "accelerometer white noise density")
    gyro_bias_rw_rad_s2_rthz: float = _p("EKF_GB_RW", 0.0, 0.1, "rad/s^2/rtHz",
                                         "gyro bias random walk")
    accel_bias_rw_m_s3_rthz: float = _p("EKF_AB_RW", 0.0, 1.0, "m/s^3/rtHz",
                                        "accelerometer bias random walk")
    gps_hgt_offset_gain: float = _c(0.0, 1.0)
    mag_heading_sigma_deg: float = _p("EKF_HDG_NOISE", 0.01, 90.0, "deg",
                                      "magnetometer heading noise (1 sigma)")
    reset_timeout_s: float = _p("EKF_RESET_TOUT", 0.1, 600.0, "s",
                                "a measurement rejected this long resets its state to it")
    baro_stuck_s: float = _p("EKF_BARO_STUCK", 0.05, 60.0, "s",
                             "a baro repeating its value exactly this long is stuck")
    pos_accuracy_max_m: float = _p("EKF_POS_ACC_MAX", 0.1, 1000.0, "m",
                                   "position invalid (failsafe) beyond this horizontal accuracy")

