# Task 2 (DESIGN 6). The paper flies all four tasks 'in faulty operation mode'
# without listing Task 2's faults; we use Task 1's.
name: task2_rigid_truth
description: "Task 2: slant rectangle (2 -> 5 m on the first x leg), Task 1's faults at 15 s; rigid plant"
mission: ../missions/task2_slant_rectangle.yaml
duration_s: 30.0
run_s: 40.0
controller: at2fbc
estimator: truth
model: rigid
noise: false
seed: 1
initial_yaw_rad: 0.0
faults:   # DESIGN 6: at 15 s (the paper's "60 s" is erratum 4)
  - {t_s: 15.0, motor: 1, loss: 0.95}
  - {t_s: 15.0, motor: 2, loss: 0.95}
  - {t_s: 15.0, motor: 5, loss: 0.5}
expectations:   # measured 2026-12-17: x 9.53, y 3.86, z 0.29, phi 0.49, theta 0.79, psi 0.23
  no_crash: true
  mission_completed: true
  iae_max: {x: 12.0, y: 5.0, z: 0.45, phi: 0.65, theta: 1.0, psi: 0.3}
