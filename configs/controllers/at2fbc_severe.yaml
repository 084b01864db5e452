# AT2FBC SEVERE-LOSS gains for active fault tolerance (issue 10; autopilot/fault_manager.py).
# Every constant of at2fbc.yaml (whose comments below explain them) except the implicit
# bounds and the position part of the coupled surfaces, made gentler: flown with --ftc once a
# peripheral rotor is declared lost with k_hat < 0.04 (beta above 0.96). at2fbc.yaml's rate
# bound 0.17 rad/s is what Task 1's 0.02 N m (beta 0.95) can brake; with beta 0.97 only
# 0.012 N m is left and Task 1 drifts on the EKF with and without FTC at faults 12.5-17.5 s
# (configs/campaigns/task1_ftc_survival.yaml). Here: rate_max 0.12 rad/s, tilt_max 0.08 rad,
# |c1| 0.8, |c2| 0.4 (c3 7.5: g = 9.81: p^3 + 7.5 p^2 + 7.85 p + 3.92, roots -6.36 and -0.57 +- 0.54j).
# Measured in process (EKF, seed 1, beta1 = beta2 = 0.97, beta5 = 0.5): completes with the fault
# at 12.5, 15 and 22.5 s (x IAE 19.0, 18.3, 2.8), where at2fbc.yaml drifts at 12.5 and 15 s.
k1_z: 4.0            # deviation: without sigma-modification's leak in z (leakage
                     # below) what theta_1 learns in the climb transients decays
                     # through s_z; 4 /s keeps the healthy z IAE at 0.062 (2: 0.070)
k1_phi: 100.0        # deviation (see above): roll-rate loop stiffness
k1_theta: 100.0      # deviation: pitch-rate loop stiffness
k1_psi: 10.0         # deviation: yaw must be held tightly after the coaxial fault
k2_init: 1.0         # Table 1: k_j2(0) = 1 (adapted by Eq. 33)
sigma_theta: 0.01    # Table 1
gamma_theta: 100.0   # Table 1
sigma_k: 0.1         # Table 1
gamma_k: 10.0        # ours: sigma_k gamma_k = 1 /s, the leak rate of theta (sigma_theta gamma_theta)
eps: 0.001           # Table 1: eps_v = 1e-3
c_z: 2.0             # ours: e_z' = -c_z e_z on s_z = 0, as fast as the reaching rate k_j1
c_psi: 2.0           # ours: same for yaw
# Coupled surfaces: |c1| = 12/g, |c2| = 8/g (the GFDTSMC surface numbers of
# Table 2) and c3 = 7.5: on s = 0 the position error obeys p^3 + 7.5 p^2 + 12 p + 8,
# roots -5.6 and -0.94 +- 0.73j (damping 0.79). c3 = 6 would be (p + 2)^3, but the
# attitude part must be clearly faster than the position part for the fault case
# (see above); the tilt bound, not these poles, sets the speed on Task 1's legs.
# NED signs: x'' ~ -g theta -> c1, c2 < 0; y'' ~ +g phi -> c1, c2 > 0 (DESIGN 4).
c1_theta: -0.8   # severe (see the header)
c2_theta: -0.4   # severe (see the header)
c3_theta: 7.5
c1_phi: 0.8   # severe (see the header)
c2_phi: 0.4   # severe (see the header)
c3_phi: 7.5
tilt_max: 0.08   # severe (see the header)
                     # of horizontal acceleration: Task 1's 0.8 m/s velocity steps take < 1 s
rate_max: 0.12   # severe (see the header)
                     # 0.17 rad/s within 0.03 rad (see above for why not more)
u1_min_g: 0.1        # ours: U1 stays above 10 % of the nominal weight (> 0)
u1_max_g: 2.5        # ours: about the rotors' total thrust capacity (2.9 m g from the pair alone)
model_terms: 1       # 1 = measured/nominal terms explicit (flies better, see bench/task1_inprocess.py); 0 = paper form
fuzzy_inputs: 0      # the paper's inputs (Sec. 5): (z, z'), (phi, phi'), (theta, theta'), (psi, psi')
mf_sigma: 0.25       # ours: centres 0.5 apart, neighbours cross at exp(-1/2) = 0.61
lmf_ratio: 0.8       # Eq. (9)
sc_z: 5.0            # m: the tasks fly at 0..5 m altitude
sc_dz: 2.0           # m/s: climb rates of the tasks are 0.6 m/s, transients below 2
sc_att: 0.5          # rad: within the tilt bound
sc_datt: 2.0         # rad/s
sc_psi: 3.14159265   # rad: the whole circle
sc_dpsi: 2.0         # rad/s
# Leakage of Eq. (32). sigma-modification (leakage: 0, the paper's) keeps theta at
# s alpha / sigma, so a constant disturbance d is only held with a standing error
# s = d / (k_1 + |alpha|^2 / sigma_theta): after rotor 5 loses half its thrust the
# yaw torque shifts by 0.27 N m and psi stays 0.062 rad off its reference, z 5 cm
# (tests/test_control_adaptation.py). The psi input scales do not help (sc_psi
# 0.3 .. 3.14 or error inputs: 0.062 .. 0.067 rad); it is the leak. Switching-sigma
# (leakage: 1; Ioannou & Tsakalis 1986) leaks only outside ||theta_i|| <= M0 and
# learns it to 0.000 rad. M0 = 50 is ~3x the largest ||theta|| of z and psi in
# Task 1 (15 and 13). Roll and pitch keep sigma-modification (m0_att: 0): there the
# weak side saturates after the faults, s stays large, and the leak is what stops
# theta winding up (without it: y IAE 300+); its offset costs nothing there since
# k = 100 makes s tiny (e = s / c2 < 1 cm).
leakage: 1
m0_z: 50.0
m0_att: 0.0
m0_psi: 50.0
