# Task 1 in 3 m/s wind with moderate turbulence (issue 10, item 0): the detector against a real disturbance.
name: task1_rigid_wind
description: "Task 1 in 3 m/s wind from the west with 1 m/s Dryden turbulence; beta1 = beta2 = 0.95, beta5 = 0.5 at 15 s; rigid plant, truth estimator, active FTC"
mission: ../missions/task1_rectangle.yaml
duration_s: 30.0
run_s: 40.0
controller: at2fbc
estimator: truth
ftc: true
model: rigid
noise: false
seed: 1
initial_yaw_rad: 0.0
faults:
  - {t_s: 15.0, motor: 1, loss: 0.95}
  - {t_s: 15.0, motor: 2, loss: 0.95}
  - {t_s: 15.0, motor: 5, loss: 0.5}
wind: {speed_m_s: 3.0, direction_deg: 270.0, turbulence: 1.0}
expectations:   # issue 10: no false alarm in wind, Task 1's faults still estimated within 0.1 in 3 s
  no_crash: true
  fdi_max_delay_s: 0.2
  fdi_max_error: 0.1
