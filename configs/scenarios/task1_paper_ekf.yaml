# Task 1 (DESIGN 6).
name: task1_paper_ekf
description: "Task 1: horizontal rectangle, beta1 = beta2 = 0.95 and beta5 = 0.5 at 15 s; paper plant, ekf estimator"
mission: ../missions/task1_rectangle.yaml
duration_s: 30.0
run_s: 40.0
controller: at2fbc
estimator: ekf
model: paper
nominal_airframe: ../autopilot/nominal_airframe_eq2.yaml   # Eq. (2)'s spin signs, as this plant's (README)
noise: true
seed: 1
initial_yaw_rad: 0.0
faults:   # DESIGN 6: at 15 s (the paper's "60 s" is erratum 4)
  - {t_s: 15.0, motor: 1, loss: 0.95}
  - {t_s: 15.0, motor: 2, loss: 0.95}
  - {t_s: 15.0, motor: 5, loss: 0.5}
expectations:   # measured 2026-12-20 with the Eq. (2) nominal file: x 5.24, y 5.49, z 0.51; max |x| 0.64 m, |y| 0.93 m
  no_crash: true
  mission_completed: true
  iae_max: {x: 6.5, y: 6.5, z: 0.8}
  max_error: {x: 1.5, y: 1.5}
paper:   # Table 3 (Task 1, faulty), IAE
  at2fbc: {x: 1.4676, y: 1.6185, z: 0.1092, phi: 0.1936, theta: 0.1974, psi: 0.0259}
  gfdtsmc: {x: 4.65, y: 3.720, z: 7.376, phi: 0.125, theta: 0.130, psi: 10.03}
  ibsmc: {x: 5.813, y: 5.152, z: 9.220, phi: 0.157, theta: 0.16, psi: 12.512}
  bc: {x: 7.267, y: 6.441, z: 11.525, phi: 0.197, theta: 0.20, psi: 15.640}
