# Task 3 (DESIGN 6): mass and inertia uncertainty, faults off.
name: task3_paper_truth
description: "Task 3: Task 1 path, mass and inertia +20 % from 10 s to 20 s, no actuator faults; paper plant"
mission: ../missions/task1_rectangle.yaml
duration_s: 30.0
run_s: 40.0
controller: at2fbc
estimator: truth
model: paper
nominal_airframe: ../autopilot/nominal_airframe_eq2.yaml   # Eq. (2)'s spin signs, as this plant's (README)
noise: false
seed: 1
initial_yaw_rad: 0.0
plant_changes:
  - {t_s: 10.0, mass_scale: 1.2, inertia_scale: 1.2}
  - {t_s: 20.0, mass_scale: 1.0, inertia_scale: 1.0}
expectations:   # measured 2026-12-17: x 4.80, y 3.17, z 0.12, phi 0.46, theta 0.59, psi 0.11; max |z error| 0.063 m
  no_crash: true
  mission_completed: true
  iae_max: {x: 6.0, y: 4.0, z: 0.2, phi: 0.6, theta: 0.75, psi: 0.15}
  max_error: {z: 0.08}
