# Seeded random draws on Task 1 (real sensors, rigid plant): 40 runs, each with its own noise
# seed, the paper's fault set (beta1 = beta2 = 0.95, beta5 = 0.5) scaled by loss_scale (clipped
# to 1) and moved to fault_time_s, for AT2FBC or PID. The heat map bins the two ranges.
name: task1_random
description: "Task 1 (rigid plant, EKF): random loss scale and fault time, AT2FBC or PID"
scenarios: [../scenarios/task1_rigid_ekf.yaml]
random:
  runs: 40
  seed: 2026
  loss_scale: {low: 0.6, high: 1.05}
  fault_time_s: {low: 8.0, high: 25.0}
  controller: [at2fbc, pid]
scenario_expectations: false
heatmap: [loss_scale, fault_time_s]
