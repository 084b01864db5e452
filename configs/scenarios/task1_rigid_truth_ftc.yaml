# Task 1 with ACTIVE fault tolerance (issue 10; mq-autopilot --ftc): fast gains while healthy, the
# fault-tolerant gains from the first FDI decision and for 150 ms after each corner (the manoeuvre
# guard, autopilot/fault_manager.py), effectiveness-aware allocation of degraded rotors.
name: task1_rigid_truth_ftc
description: "Task 1 with active FTC: beta1 = beta2 = 0.95 and beta5 = 0.5 at 15 s; rigid plant, truth estimator"
mission: ../missions/task1_rectangle.yaml
duration_s: 30.0
run_s: 40.0
controller: at2fbc
estimator: truth
ftc: true
model: rigid
noise: false
seed: 1
initial_yaw_rad: 0.0
faults:
  - {t_s: 15.0, motor: 1, loss: 0.95}
  - {t_s: 15.0, motor: 2, loss: 0.95}
  - {t_s: 15.0, motor: 5, loss: 0.5}
expectations:   # mq-scenario run 2026-12-21 (recovered gains, rate bounds, the allocator's lost-rotor cut): x 4.10, y 3.20, z 0.111, psi 0.127 (2026-12-20, before the recovered gains: x 7.43, y 3.35)
  no_crash: true
  mission_completed: true
  iae_max: {x: 8.0, y: 4.5, z: 0.3, psi: 0.3}
  fdi_max_delay_s: 0.2
  fdi_max_error: 0.05
