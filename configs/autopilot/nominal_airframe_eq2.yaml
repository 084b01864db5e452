# The autopilot's NOMINAL model of the modified quadrotor (paper Sec. 5), with the paper's Eq. (2)
# spin signs: Wbar = W1 - W2 + W3 - W4 + W5 - W6. For flights on the paper plant (`model: paper`),
# whose gyroscopic term is Eq. (2) as written: its allocator then nulls the momentum that plant has.
# Only autopilot/ reads it; it differs from nominal_airframe.yaml in rotors.spin_sign alone.
mass_kg: 2.45
arm_length_m: 0.25
inertia_kg_m2: [0.038, 0.033, 0.079]      # Ix, Iy, Iz
rotor_inertia_kg_m2: 5.0e-4               # JH, gyroscopic term of Eq. (1)
linear_drag_n_s_m: [1.0e-3, 1.0e-3, 1.0e-3]      # k1..k3 (k1 is cut off in the paper; DESIGN 3)
angular_drag_n_m_s_rad: [1.2e-3, 1.2e-3, 1.2e-3] # k4..k6
gravity_m_s2: 9.81
rotors:
  # Motors 1..4 peripheral (Kt, Kd), 5 and 6 the coaxial pair (K't, K'd).
  thrust_coeff_n_s2: [7.0e-7, 7.0e-7, 7.0e-7, 7.0e-7, 8.0e-6, 8.0e-6]
  drag_torque_coeff_n_m_s2: [1.0e-8, 1.0e-8, 1.0e-8, 1.0e-8, 4.0e-7, 4.0e-7]
  # The paper gives no limits; these are ours (DESIGN 3.3).
  # Coaxial pair: hover alone needs 2 K't W^2 = m g -> W = 1225 rad/s. Task 1's
  # faults (beta5 = 0.5) force 0.5 W5^2 ~= W6^2 for yaw balance, so W5 ~ 1732 rad/s
  # with W6 ~ 1225; 2100 rad/s leaves 47 % thrust margin on rotor 5 there and a
  # healthy thrust-to-weight of 2.9 from the pair alone.
  # Peripheral: 1500 rad/s gives 1.6 N per rotor and l Kt W^2 = 0.39 N m of roll or
  # pitch torque (10 rad/s^2 on Ix), while at 5 % effectiveness (beta = 0.95)
  # rotor 1 still offers 0.02 N m, enough against drag and gyroscopic torques.
  speed_max_rad_s: [1500.0, 1500.0, 1500.0, 1500.0, 2100.0, 2100.0]
  # First-order motor lag. 20 ms is typical of 0.3-0.5 m class propellers on
  # brushless ESCs (rotorpy uses 5 ms for a 30 g craft, Sun et al. 33 ms for a
  # Bebop); it is well inside the 250 Hz control period times the attitude
  # bandwidth the gains of Table 1 ask for (about 2-5 rad/s).
  time_constant_s: 0.02
  # Spin sign per rotor (+1: angular momentum along +z_B). nominal_airframe.yaml has the physical
  # [1, -1, 1, -1, -1, 1] (a reaction torque opposes the spin); Eq. (2) flips the pair's.
  spin_sign: [1, -1, 1, -1, 1, -1]
