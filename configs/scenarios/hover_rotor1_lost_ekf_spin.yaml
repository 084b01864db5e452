# One peripheral rotor lost in hover (issue 11): rotor 1 at 30 s. Roll torque is left one way
# only (`mq-sim feasibility --loss 1=1`); once the FDI decides rotor 1 lost the fault manager (--ftc)
# switches rotor 3 off too and to the relaxed hover: the body spins at +10 rad/s and the remaining pitch pair
# steers the thrust axis (autopilot/control/spin.py). Then the mission lands and disarms.
name: hover_rotor1_lost_ekf_spin
description: "Rotor 1 lost alone at 30 s in hover (Mueller's single failure), the vehicle spins, holds and lands; rigid plant, EKF"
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
  - {t_s: 30.0, motor: 1, loss: 1.0}
expectations:   # issue 11's done-when: from 5 s after the loss the horizontal error < 0.5 m and
  # |z| < 0.3 m; the mission's landing is reached and the vehicle disarms.
  no_crash: true
  mission_completed: true
  max_error_from_s: 35.0
  max_horizontal_error: 0.5
  max_error: {z: 0.3}
  landed_and_disarmed: true
