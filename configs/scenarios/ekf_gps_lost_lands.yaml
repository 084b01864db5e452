# GPS lost for good in hover (issue 16): the EKF dead-reckons with a growing horizontal
# accuracy; once it passes EKF_POS_ACC_MAX (5 m) the estimate is invalid and the
# commander's position-loss failsafe lands the vehicle (STATUSTEXT "Position estimate
# lost: failsafe LAND"), which then disarms on the ground.
name: ekf_gps_lost_lands
description: "Hover at 3 m; GPS off from 5 s on; EKF accuracy -> position-loss failsafe -> LAND"
mission: ../missions/task4_hold.yaml
duration_s: 30.0
run_s: 40.0
controller: at2fbc
estimator: ekf
model: rigid
noise: true
seed: 1
initial_yaw_rad: 0.2
sensor_faults:
  - {t_s: 5.0, unit: gps, kind: "off"}
expectations:   # measured 2026-12-20: the failsafe 20 s after the start, 15 s after the loss
  # (accuracy 5 m; true drift then 4.2 m, 11.7 m when it reached the ground at 27 s),
  # touchdown detected at 30 s, disarmed at 32 s. The window ends before
  # the disarm: the reference stops with it. Claims beyond no_crash are in the STATUSTEXT
  # and tests/test_commander_flight.py (position loss -> LAND once, landing kept).
  no_crash: true
