# A stuck barometer (issue 16) while climbing at 0.6 m/s: the EKF sees the value repeat,
# declares it stuck after EKF_BARO_STUCK (0.5 s, STATUSTEXT "EKF: baro stuck") and takes
# its height from the GPS instead.
name: ekf_baro_stuck
description: "Take off to 3 m; baro stuck from 2 s (mid-climb, sensor fault STUCK); EKF"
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
  - {t_s: 2.0, unit: baro, kind: stuck}
expectations:   # measured 2026-12-20: max |z| 0.428 m (unfaulted: 0.07 m); detected 0.5 s after it stuck
  no_crash: true
  max_error: {z: 1.0}
