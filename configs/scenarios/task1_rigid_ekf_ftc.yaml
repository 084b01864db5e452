# Task 1 on the EKF with ACTIVE fault tolerance (issue 10; mq-autopilot --ftc): task1_rigid_ekf.yaml plus ftc.
name: task1_rigid_ekf_ftc
description: "Task 1 with active FTC: beta1 = beta2 = 0.95 and beta5 = 0.5 at 15 s; rigid plant, ekf estimator"
mission: ../missions/task1_rectangle.yaml
duration_s: 30.0
run_s: 40.0
controller: at2fbc
estimator: ekf
ftc: true
model: rigid
noise: true
seed: 1
initial_yaw_rad: 0.0
faults:   # DESIGN 6: at 15 s (the paper's "60 s" is erratum 4)
  - {t_s: 15.0, motor: 1, loss: 0.95}
  - {t_s: 15.0, motor: 2, loss: 0.95}
  - {t_s: 15.0, motor: 5, loss: 0.5}
expectations:   # task1_rigid_ekf.yaml's limits; measured 2026-12-21 (mq-scenario run task1_rigid_ekf_ftc):
                # x 4.24, y 3.68, z 0.42, phi 0.64, theta 0.65, psi 0.27 (2026-12-20: x 7.13, y 3.58)
  no_crash: true
  mission_completed: true
  iae_max: {x: 9.5, y: 5.5, z: 1.0, phi: 0.75, theta: 0.9, psi: 0.4}
paper:   # Table 3 (Task 1, faulty), IAE
  at2fbc: {x: 1.4676, y: 1.6185, z: 0.1092, phi: 0.1936, theta: 0.1974, psi: 0.0259}
  gfdtsmc: {x: 4.65, y: 3.720, z: 7.376, phi: 0.125, theta: 0.130, psi: 10.03}
  ibsmc: {x: 5.813, y: 5.152, z: 9.220, phi: 0.157, theta: 0.16, psi: 12.512}
  bc: {x: 7.267, y: 6.441, z: 11.525, phi: 0.197, theta: 0.20, psi: 15.640}
