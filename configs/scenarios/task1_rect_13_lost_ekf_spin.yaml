# The Task 1 rectangle flown in the relaxed hover (issue 11): rotors 1 and 3 lost at 8 s (in the
# climb-out, before the first leg at 5-10 s ends); with --ftc the vehicle spins and flies the
# remaining legs with the spin controller's position loop, yaw references ignored.
name: task1_rect_13_lost_ekf_spin
description: "Task 1 rectangle with rotors 1 and 3 lost at 8 s, flown spinning; rigid plant, EKF"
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
faults:
  - {t_s: 8.0, motor: 1, loss: 1.0}
  - {t_s: 8.0, motor: 3, loss: 1.0}
expectations:   # issue 11's done-when: every item reached and the worst horizontal error over the
  # window < 1.0 m (measured 2026-12-20, seed 1: max |x| 0.51 m, |y| 0.50 m, |z| 0.07 m)
  no_crash: true
  mission_completed: true
  max_horizontal_error: 1.0
  max_error: {z: 0.3}
