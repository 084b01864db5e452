# The severe partial loss of issue 11 in hover: beta1 = beta2 = 0.97 at 30 s, with --ftc. Both
# rotors are decided LOST (k_hat < 0.25) within the fault manager's 0.3 s wait, so no peripheral
# pair is left for a relaxed hover and the rule keeps the yaw-holding fault-tolerant gains
# (autopilot/fault_manager.py _spin_rule). Measured 2026-12-20: no spin; the hover holds.
name: hover_12_097_ekf_ftc
description: "Severe partial loss in hover: beta1 = beta2 = 0.97 at 30 s, --ftc; rigid plant, EKF"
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
  - {t_s: 30.0, motor: 1, loss: 0.97}
  - {t_s: 30.0, motor: 2, loss: 0.97}
expectations:   # measured: from 5 s after the loss max |x| 0.11, |y| 0.14, |z| 0.03 m; lands, disarms
  no_crash: true
  mission_completed: true
  max_error_from_s: 35.0
  max_error: {x: 0.35, y: 0.35, z: 0.3}
  landed_and_disarmed: true
