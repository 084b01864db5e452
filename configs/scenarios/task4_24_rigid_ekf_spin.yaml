# Task 4 flown as a real vehicle can (issue 11): rotors 2 and 4 lost at 30 s; the FDI decides
# them lost, yaw-holding hover is infeasible (no roll torque), and the fault manager (--ftc)
# switches to the relaxed hover: the body spins at -10 rad/s and the remaining roll pair
# steers the thrust axis (autopilot/control/spin.py). Then the mission lands and disarms.
name: task4_24_rigid_ekf_spin
description: "Task 4 with the relaxed hover: rotors 2 and 4 lost at 30 s, the vehicle spins, holds and lands; rigid plant, EKF"
mission: ../missions/task4_hold_land.yaml
duration_s: 50.0
run_s: 65.0
controller: at2fbc
estimator: ekf
ftc: true
model: rigid
noise: true
seed: 1
initial_yaw_rad: -0.8
faults:
  - {t_s: 30.0, motor: 2, loss: 1.0}
  - {t_s: 30.0, motor: 4, loss: 1.0}
expectations:   # issue 11's done-when: from 5 s after the loss the horizontal error < 0.5 m and
  # |z| < 0.3 m; the mission's landing is reached and the vehicle disarms.
  no_crash: true
  mission_completed: true
  max_error_from_s: 35.0
  max_horizontal_error: 0.5
  max_error: {z: 0.3}
  landed_and_disarmed: true
