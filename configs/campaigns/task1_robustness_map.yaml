# The robustness map of issue 12: how strong a loss of motors 1 and 2 (beta5 = 0.5 as in the paper),
# and how late, each controller survives - AT2FBC, AT2FBC without adaptation, and the baselines
# with AT2FBC's envelope (bc_bounded, ibsmc_bounded, pid_bounded, gfdtsmc_bounded). Task 1 on the SITL
# truth stream (no noise: one run per cell), rigid plant. 5 losses x 4 fault times x 6 controllers = 120 runs.
# Success: the default (no crash, mission completed, max horizontal error < 5 m).
name: task1_robustness_map
description: "Task 1 (rigid, truth): beta1 = beta2 x fault time x controller (AT2FBC and the bounded baselines)"
scenarios: [../scenarios/task1_rigid_truth.yaml]
grid:
  controller: [at2fbc, at2fbc_noadapt, bc_bounded, ibsmc_bounded, pid_bounded, gfdtsmc_bounded]
  faults:
    - [{t_s: 15.0, motor: 1, loss: 0.8}, {t_s: 15.0, motor: 2, loss: 0.8}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.9}, {t_s: 15.0, motor: 2, loss: 0.9}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.95}, {t_s: 15.0, motor: 2, loss: 0.95}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.97}, {t_s: 15.0, motor: 2, loss: 0.97}, {t_s: 15.0, motor: 5, loss: 0.5}]
    - [{t_s: 15.0, motor: 1, loss: 0.99}, {t_s: 15.0, motor: 2, loss: 0.99}, {t_s: 15.0, motor: 5, loss: 0.5}]
  fault_time_s: [10.0, 15.0, 20.0, 25.0]
scenario_expectations: false
heatmap: [fault_time_s, faults]
