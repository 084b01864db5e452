# The relaxed hover (issue 11) over noise seeds: Task 4's rotors 1+3, rotors 2+4 and a single
# peripheral rotor lost in hover, and the Task 1 rectangle with rotors 1+3 lost, each on the
# EKF with --ftc over 10 seeds: 40 runs. Success is each scenario's own expectations (the
# issue's done-when: horizontal error < 0.5 m from 5 s after the loss, altitude < 0.3 m, lands
# and disarms; the rectangle: every item reached, horizontal < 1.0 m).
name: spin_seeds
description: "Relaxed hover on the EKF: 4 loss cases x 10 seeds, each judged by its scenario's expectations"
scenarios: [../scenarios/task4_rigid_ekf_spin.yaml, ../scenarios/task4_24_rigid_ekf_spin.yaml,
            ../scenarios/hover_rotor1_lost_ekf_spin.yaml, ../scenarios/task1_rect_13_lost_ekf_spin.yaml]
grid:
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
