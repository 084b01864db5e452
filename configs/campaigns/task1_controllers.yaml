# Every controller on Task 1 (real sensors, rigid plant, the paper's faults at 15 s) over 10
# noise seeds: 50 runs. Success: the default (no crash, mission completed, max horizontal
# error < 5 m); the scenario's IAE limits are AT2FBC's, so they are not applied here.
name: task1_controllers
description: "Task 1 (rigid plant, EKF, faults at 15 s): every controller x 10 seeds"
scenarios: [../scenarios/task1_rigid_ekf.yaml]
grid:
  controller: [at2fbc, gfdtsmc, ibsmc, bc, pid]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
scenario_expectations: false
