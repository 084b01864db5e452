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
noise: false
seed: 1
initial_yaw_rad: 0.0
faults:   # DESIGN 6: at 15 s (the paper's "60 s" is erratum 4)
  - {t_s: 15.0, motor: 1, loss: 0.95}
  - {t_s: 15.0, motor: 2, loss: 0.95}
  - {t_s: 15.0, motor: 5, loss: 0.5}
expectations:   # airborne, path lost after the faults (x ~250 m, y ~80 m), as Task 1
  no_crash: true
  max_error_min: {x: 20.0, y: 20.0}
