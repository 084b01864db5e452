# The EKF dead-reckons through 10 s without GPS in hover (issue 16): the vehicle holds
# the position it believes in, so its true drift is the estimate's error.
name: ekf_gps_loss_10s
description: "Hover at 3 m; GPS off from 10 s to 20 s (sensor fault OFF); EKF"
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
  - {t_s: 10.0, unit: gps, kind: "off"}
  - {t_s: 20.0, unit: gps, kind: ok}
expectations:   # measured 2026-12-20: max |x| 0.843 m, |y| 0.199 m
  no_crash: true
  max_error: {x: 2.0, y: 2.0}
