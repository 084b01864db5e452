# Issue 12's hypotheses about the paper's Table 3: Task 1 on the paper's own model (Eq. 1-2, truth,
# the nominal file with Eq. (2)'s spin signs) with the faults as our plant applies them (rotor), as
# the paper's Box 1 writes them (box1_literal: no W^2, ~1e-6 N) and with W^2 frozen when each loss
# is set (hover_bias: a constant wrench), for every controller in both forms. Judged by the default
# success only. 3 fault models x 10 controllers = 30 runs.
name: task1_fault_models
description: "Task 1 (paper plant, truth): fault model x controller"
scenarios: [../scenarios/task1_paper_truth.yaml]
grid:
  fault_model: [rotor, box1_literal, hover_bias]
  controller: [at2fbc, at2fbc_noadapt, gfdtsmc, gfdtsmc_bounded, ibsmc, ibsmc_bounded, bc, bc_bounded, pid,
               pid_bounded]
scenario_expectations: false
heatmap: [controller, fault_model]
