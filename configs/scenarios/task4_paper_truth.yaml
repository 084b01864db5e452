# Task 4 (DESIGN 3.3, 6): with beta1 = beta3 = 1 no rotor can make roll torque (U2 = 0
# for every command; `mq-sim feasibility --loss 1=1,3=1` says so). The paper claims
# 'no visible degradation'; honest rotor-level physics cannot give that.
name: task4_paper_truth
description: "Task 4: hold at 3 m from yaw -0.8 rad, rotors 1 and 3 lost at 30 s; paper plant"
mission: ../missions/task4_hold.yaml
duration_s: 50.0
run_s: 50.5
controller: at2fbc
estimator: truth
model: paper
nominal_airframe: ../autopilot/nominal_airframe_eq2.yaml   # Eq. (2)'s spin signs, as this plant's (README)
noise: false
seed: 1
initial_yaw_rad: -0.8
faults:
  - {t_s: 30.0, motor: 1, loss: 1.0}
  - {t_s: 30.0, motor: 3, loss: 1.0}
expectations:   # as task4_rigid_truth: no excitation, no visible degradation
  no_crash: true
  max_error: {x: 0.05, y: 0.05, z: 0.1}
