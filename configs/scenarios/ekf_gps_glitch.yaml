# The EKF against a GPS glitch (issue 16): every fix 10 m north for 3 s while hovering.
# The chi-square gate rejects them all; had the filter taken them, the vehicle would have
# flown 10 m south to "hold" its wrong position.
name: ekf_gps_glitch
description: "Hover at 3 m; GPS jumps 10 m north for 3 s at 10 s (sensor fault WRONG); EKF"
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
  - {t_s: 10.0, unit: gps, kind: wrong, value: 10.0}
  - {t_s: 13.0, unit: gps, kind: ok}
expectations:   # measured 2026-12-20: max |x| 0.144 m, |y| 0.181 m (unfaulted hover: 0.144, 0.181)
  no_crash: true
  max_error: {x: 0.3, y: 0.3}
