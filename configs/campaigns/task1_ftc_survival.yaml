# Active FTC (issue 10) against today's vehicle on Task 1, real sensors (EKF), rigid plant: the
# issue's survival grid, beta1 = beta2 in {0.9, 0.95, 0.97} (beta5 = 0.5) x fault time
# {12.5, 15, 17.5, 22.5} s, noise seed 1, with FTC (task1_rigid_ekf_ftc.yaml) and without
# (task1_rigid_ekf.yaml): 24 runs. Success: the default (no crash, mission completed, max
# horizontal error < 5 m); the scenarios' IAE limits are for their nominal fault only.
name: task1_ftc_survival
description: "Task 1 (rigid, EKF): beta1 = beta2 x fault time, with and without active FTC"
scenarios: [../scenarios/task1_rigid_ekf_ftc.yaml, ../scenarios/task1_rigid_ekf.yaml]
grid:
  faults:
    - [{t_s: 15.0, motor: 1, loss: 0.9}, {t_s: 15.0, motor: 2, loss: 0.9}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.95}, {t_s: 15.0, motor: 2, loss: 0.95}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.97}, {t_s: 15.0, motor: 2, loss: 0.97}, {t_s: 15.0, motor: 5, loss: 0.5}]
  fault_time_s: [12.5, 15.0, 17.5, 22.5]
  seed: [1]
scenario_expectations: false
heatmap: [fault_time_s, faults]
