# Tuning of the sensor estimator (--estimator ekf), autopilot/estimation/.
# Strict: every key is required and no other key is allowed. Keys that are also
# MAVLink parameters (EKF_*) are listed in autopilot/estimation/config.py.
# Tuned for the sim's default sensors (DESIGN 3): HIL_SENSOR 250 Hz, mag 100 Hz,
# baro 50 Hz, GPS 10 Hz; 1-sigma accel 0.05 m/s^2, gyro 0.003 rad/s, mag 0.003 G,
# baro 0.01 hPa (~0.09 m), GPS 0.3 m / 0.5 m / 0.05 m/s; biases up to
# 0.05 m/s^2 (accel) and 0.002 rad/s (gyro).

gravity_m_s2: 9.81                 # must match the nominal airframe's gravity
init_time_s: 1.0                   # accel/gyro/mag averaged on the ground before the first attitude
origin_fixes: 20                   # 2 s of 3-D fixes averaged into the local origin (GPS 0.3 m -> ~7 cm)
gps_min_fix_type: 3                # GPS_FIX_TYPE_3D_FIX
gps_aid_max_gap_s: 0.3             # a GPS velocity change over a longer gap does not correct tilt
init_pos_sigma_m: 1.0              # after a gate reset (the origin sets its own from origin_fixes)
init_vel_sigma_m_s: 0.5
init_accel_bias_sigma_m_s2: 0.1    # the accelerometer's bias is up to 0.05 m/s^2

# Attitude filter (Mahony et al. 2008). With GPS the tilt reference is the GPS
# velocity change over each 0.1 s interval (0.05 m/s noise against g * 0.1 s = 0.98 m/s):
# kp_tilt 0.3 /s (3.3 s time constant) keeps that noise to ~0.2 deg RMS; 1.0 gives
# 1.5 times the tilt RMS in the rectangle, 0.15 gains little. Heading: 0.5 /s against mag noise of 0.6 deg per sample.
# ki sets the gyro-bias loop (0.002 rad/s learned to 1e-4 in ~60 s from zero; on the
# ground the 1 s average starts it at ~3e-4). Until then the attitude error is b/kp.
att_kp_tilt: 0.3
att_kp_yaw: 0.5
att_ki_bias: 0.02
att_bias_err_max_deg: 3.0          # learn the bias only below 3 deg of error (up to 0.016 rad/s)
att_accel_gate: 0.1                # without GPS, trust gravity only while | |f| - g | < 0.1 g
att_gps_coast_s: 10.0              # gyro-only tilt after a GPS loss (bias known to ~1e-4 rad/s)
att_converged_deg: 2.0
mag_declination_deg: 0.0           # the sim's field (0.30, 0.0, 0.30) G points north
gyro_bias_max_rad_s: 0.05

# Position/velocity filters (per NED axis). The acceleration noise density covers
# the IMU's white noise (0.05 m/s^2 at 250 Hz = 0.003 m/s^2/rtHz) plus g times the
# attitude error, which dominates.
accel_noise_m_s2_rthz: 0.02
accel_bias_rw_xy_m_s3_rthz: 0.01   # horizontal: accel bias seen in the world turns with yaw, tilt errors
accel_bias_rw_z_m_s3_rthz: 0.002
gps_pos_h_sigma_m: 0.3
gps_pos_v_sigma_m: 0.5
gps_vel_sigma_m_s: 0.05
baro_sigma_m: 0.09
innov_gate_sigma: 5.0
gate_reset_count: 10               # rejections in a row (1 s of GPS, 0.2 s of baro): restart the axis there
pos_valid_timeout_s: 5.0

# The error-state EKF (--estimator ekf, autopilot/estimation/eskf.py). It also reads
# gravity, init_time_s, origin_fixes, gps_min_fix_type, init_pos_sigma, init_vel_sigma,
# att_converged_deg, mag_declination, gyro_bias_max, the GPS and baro sigmas,
# innov_gate_sigma and pos_valid_timeout_s above; the rest above is the complementary
# filter's (--estimator complementary).
# Noise densities are the sim's white noise times sqrt(dt): gyro 0.003 rad/s at 250 Hz
# = 1.9e-4 rad/s/rtHz, accel 0.05 m/s^2 -> 3.2e-3 m/s^2/rtHz; both rounded up for
# the motor-vibration-free but discretised model.
cov_period_s: 0.01                 # covariance predicted on the IMU deltas at 100 Hz (as EKF2)
init_tilt_sigma_deg: 1.0           # levelled from gravity on the ground (accel bias 0.05 -> 0.3 deg)
init_yaw_sigma_deg: 5.0
accel_bias_prior_sigma_m_s2: 0.03  # uniform +-0.05 has sigma 0.029: the horizontal bias is barely
                                   # observable in level flight, so the prior decides much of the tilt
gyro_noise_rad_s_rthz: 0.0003
imu_accel_noise_m_s2_rthz: 0.005
gyro_bias_rw_rad_s2_rthz: 0.00001
accel_bias_rw_m_s3_rthz: 0.0001
gps_hgt_offset_gain: 0.01          # GPS-minus-baro height offset learned over ~100 fixes (10 s)
mag_heading_sigma_deg: 2.0         # field noise 0.003 G on 0.3 G horizontal: 0.6 deg per sample
reset_timeout_s: 5.0               # EKF2 resets after 5 s (EKF2_REQ... timeouts)
baro_stuck_s: 0.5                  # 25 identical fresh samples (real noise never repeats)
pos_accuracy_max_m: 5.0
