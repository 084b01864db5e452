# Magnetic interference (issue 16): 0.15 G along body y for 10 s (27 deg of apparent
# heading). The heading gate rejects it and the gyro carries the yaw.
name: ekf_mag_interference
description: "Hover at 3 m; mag disturbed by 0.15 G from 10 s to 20 s (sensor fault WRONG); EKF"
mission: ../missions/task4_hold.yaml
duration_s: 25.0
run_s: 26.0
controller: at2fbc
estimator: ekf
model: rigid
noise: true
seed: 1
initial_yaw_rad: 0.2
sensor_faults:
  - {t_s: 10.0, unit: mag, kind: wrong, value: 0.15}
  - {t_s: 20.0, unit: mag, kind: ok}
expectations:   # measured 2026-12-20: max |psi error| 0.0097 rad (0.56 deg); 5 deg = 0.0873 rad
  no_crash: true
  max_error: {psi: 0.0873}
