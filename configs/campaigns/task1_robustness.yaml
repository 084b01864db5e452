# AT2FBC on Task 1 (real sensors, rigid plant): how strong a loss of motors 1 and 2, and how
# late, it survives. beta1 = beta2 in {0.8 .. 0.99} (beta5 = 0.5 as in the paper) x the fault
# time x 3 noise seeds = 90 runs. Success: the default (no crash, mission completed, max
# horizontal error < 5 m); the scenario's own IAE limits are for its nominal fault only.
name: task1_robustness
description: "AT2FBC, Task 1 (rigid plant, EKF): beta1 = beta2 x fault time x 3 seeds"
scenarios: [../scenarios/task1_rigid_ekf.yaml]
grid:
  controller: [at2fbc]
  faults:
    - [{t_s: 15.0, motor: 1, loss: 0.8}, {t_s: 15.0, motor: 2, loss: 0.8}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.9}, {t_s: 15.0, motor: 2, loss: 0.9}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.95}, {t_s: 15.0, motor: 2, loss: 0.95}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.97}, {t_s: 15.0, motor: 2, loss: 0.97}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.99}, {t_s: 15.0, motor: 2, loss: 0.99}, {t_s: 15.0, motor: 5, loss: 0.5}]
  fault_time_s: [10.0, 12.5, 15.0, 17.5, 20.0, 22.5]
  seed: [1, 2, 3]
scenario_expectations: false
heatmap: [fault_time_s, faults]
