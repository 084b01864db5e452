# Task 2 (DESIGN 6). The paper flies all four tasks 'in faulty operation mode'
# without listing Task 2's faults; we use Task 1's.
name: task2_paper_truth
description: "Task 2: slant rectangle (2 -> 5 m on the first x leg), Task 1's faults at 15 s; paper plant"
mission: ../missions/task2_slant_rectangle.yaml
duration_s: 30.0
run_s: 40.0
controller: at2fbc
estimator: truth
model: paper
nominal_airframe: ../autopilot/nominal_airframe_eq2.yaml   # Eq. (2)'s spin signs, as this plant's (README)
noise: false
seed: 1
initial_yaw_rad: 0.0
faults:   # DESIGN 6: at 15 s (the paper's "60 s" is erratum 4)
  - {t_s: 15.0, motor: 1, loss: 0.95}
  - {t_s: 15.0, motor: 2, loss: 0.95}
  - {t_s: 15.0, motor: 5, loss: 0.5}
expectations:   # measured 2026-12-20 with the Eq. (2) nominal file: x 5.08, y 5.19, z 0.28; max |x| 0.81 m, |y| 1.16 m
  no_crash: true
  mission_completed: true
  iae_max: {x: 6.0, y: 6.0, z: 0.4}
  max_error: {x: 1.5, y: 1.6}
