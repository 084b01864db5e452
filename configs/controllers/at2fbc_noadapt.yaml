# AT2FBC with its adaptation switched off (gamma_theta = gamma_k = 0): theta stays 0 and k_j2 at its
# initial 1, so the fuzzy term contributes nothing. Why: it separates what the adaptive laws buy from
# what the envelope (tilt and rate bounds, stiff rate loops) buys. Everything else is at2fbc.yaml's;
# its comments below explain each value.
#
# AT2FBC gains (autopilot/control/at2fbc.py). Table 1 of Zeghlache et al. 2019
# where the paper gives a value; the rest are our choices, justified inline.
# Every key is a MAVLink parameter (AT_*), see the dataclass for ranges/units.
# at2fbc_table1.yaml keeps k_j1 = 2 on every channel (Table 1 exactly) for comparison.
#
# Deviations from Table 1, measured (bench/task1_inprocess.py): with Task 1's faults
# (beta1 = beta2 = 0.95) the vehicle keeps only l Kt 0.05 W_max^2 = 0.02 N m of
# right-roll and nose-down torque. k21 = k31 = 2 make s_phi, s_theta (rad/s) a
# 2 rad/s rate loop: rates build up that 0.02 N m cannot stop and it drifts away.
# A stiff rate loop plus gentle implicit setpoints (tilt_max, rate_max) keeps it
# on the path.
#
# Robustness on real sensors (bench/task1_seeds.py: Task 1 with the EKF, noise
# seeds 1-30, sim + vehicle in one process as mq-scenario flies them). After the
# faults the allocator (nominal model, no fault knowledge) still nulls the rotors'
# angular momentum, and the TRUE torque per commanded torque is then strongly
# cross-coupled: about 0.05-0.2 of the command in the weak directions, and when
# roll and pitch both ask for their weak side the momentum is no longer nulled
# (0.25-0.4 N m s) and its gyroscopic torque q H can cancel the 0.02 N m that is
# left. The previous choice (k = 60, c3 = 6, tilt 0.1, rate 0.15) met that
# deadlock at the 20 s corner in 10 of 30 seeds (y IAE 50-115). What removed it
# (sweeps of every constant below): a stiffer rate loop (k = 100: the weak
# direction keeps 5-20 % of it, i.e. 5-20 /s instead of 3-12) under a faster
# attitude part c3 = 7.5 (> 3 x the position poles), and the implicit rate
# bound 0.17 rad/s: 0.2 and above lose one seed in ten again, 0.15 costs healthy
# tracking. With tilt_max 0.12 this also tracks the healthy rectangle better
# than before (x IAE 4.63 vs 4.80). Motor lag tau = 20 ms: tau p^2 + p + k is
# 71 rad/s, damping 0.35, for k = 100.
k1_z: 4.0            # deviation: without sigma-modification's leak in z (leakage
                     # below) what theta_1 learns in the climb transients decays
                     # through s_z; 4 /s keeps the healthy z IAE at 0.062 (2: 0.070)
k1_phi: 100.0        # deviation (see above): roll-rate loop stiffness
k1_theta: 100.0      # deviation: pitch-rate loop stiffness
k1_psi: 10.0         # deviation: yaw must be held tightly after the coaxial fault
k2_init: 1.0         # Table 1: k_j2(0) = 1 (adapted by Eq. 33)
sigma_theta: 0.01    # Table 1
gamma_theta: 0.0     # adaptation off (at2fbc.yaml: Table 1's 100)
sigma_k: 0.1         # Table 1
gamma_k: 0.0         # adaptation off (at2fbc.yaml: 10)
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
c3_theta: 7.5
c1_phi: 1.2232416
c2_phi: 0.8154944
c3_phi: 7.5
tilt_max: 0.12       # ours: 6.9 deg bound on the implicit roll/pitch setpoint, about 1.2 m/s^2
                     # of horizontal acceleration: Task 1's 0.8 m/s velocity steps take < 1 s
rate_max: 0.17       # ours: bound on the implicit roll/pitch rate setpoint; 0.02 N m stops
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
