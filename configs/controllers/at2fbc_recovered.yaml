# AT2FBC RECOVERED gains for active fault tolerance (issue 10; autopilot/fault_manager.py).
# Every constant of at2fbc.yaml (whose comments below explain them) except the implicit rate
# bound and the attitude part of the coupled surfaces: flown with --ftc once the same peripheral
# rotors have been LOST for 2 s (their k_hat's sigma below 0.05), until severe or healthy again.
# Made for the authority such a loss leaves: Task 1's beta 0.95 keeps 0.0197 N m in one roll /
# pitch direction against 0.39 N m in the other, so a rotation the strong side starts can only
# be braked by the weak one. rate_max 0.12 rad/s (at2fbc.yaml: 0.17) is braked by 0.0197 N m
# within 0.012 rad (0.025 at 0.17), and c3 10 (7.5) settles the attitude faster on the bound.
# The vehicle applies rate_max only on the side that the lost rotor's weak torque must brake and
# 0.17 on the other (FaultManager.rate_bounds -> AT2FBC.set_rate_bounds): Task 1 on truth x IAE
# 6.03 with that, 6.93 with 0.12 both ways, 7.86 on at2fbc.yaml alone.
# Measured (bench/ftc_campaign.py --windows, Task 1 on truth): almost all of the post-fault x
# error is the 20 s corner (x IAE 5.3 of 7.2 after 15 s), where the weak torque and the gyroscopic
# torque of the rotors' momentum (up to 0.08 N m) set the pace. Faster gains there drift (c1, c2
# of at2fbc_fast.yaml: x IAE 77; rate 0.35: 71). Switched in earlier than ~2 s after the fault it
# costs (switch at 0.5 s: EKF seeds 1-6 median x 7.81 against 6.67 at 2 s).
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
c1_theta: -1.2232416
c2_theta: -0.8154944
c3_theta: 10   # recovered (see the header)
c1_phi: 1.2232416
c2_phi: 0.8154944
c3_phi: 10   # recovered (see the header)
tilt_max: 0.12       # ours: 6.9 deg bound on the implicit roll/pitch setpoint, about 1.2 m/s^2
                     # of horizontal acceleration: Task 1's 0.8 m/s velocity steps take < 1 s
rate_max: 0.12   # recovered (see the header)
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
