# GFDTSMC (autopilot/control/gfdtsmc.py) with AT2FBC's envelope. Why: in Table 2's form (gfdtsmc.yaml)
# the dynamic law is, for small signals, a lagged proportional law on each sliding variable:
#   u -> -(F + k s) / G  with  k = eps alpha / (eps + alpha),  lag 1 / (eps + alpha),
# because s' is the nominal model's (F' neglected), so an unmodelled force leaves a standing s
# (no integral action). Table 2's eps, alpha make k = 5 /s on roll/pitch (AT2FBC's rate loop:
# 100 /s) and 7.5 /s on z and psi. With AT2FBC's tilt and rate bounds alone (tilt_max 0.12,
# rate_max 0.17; c4 6 or 7.5) it still tips over at 17.7 s in Task 1 (truth, tests/closed_loop.py):
# after the faults the nominal model overstates the thrust by 13 N and the yaw torque by
# 0.6 N m, psi drifts at -0.5 rad/s, roll and pitch rates reach 0.4-1 rad/s on their weak
# sides (0.02 N m left) and U1 winds up to its 2.5 m g ceiling. Each change below is needed
# (same flight): with all of them x 7.86, y 3.77, z 0.33, psi 0.60; rate_max 0: drifts (x 1658);
# Table 2's eps_ua, alpha_ua: tips over at 18.0 s; Table 2's eps_fa, alpha_fa: z 1.68, psi 2.31;
# no integrals: z 1.52, psi 2.29. On the EKF (mq-scenario run task1_rigid_ekf --controller
# gfdtsmc_bounded --transport inprocess --seed N) seeds 1-10 fly, x 7.89-9.76. Changed from gfdtsmc.yaml:
c_z: 1.0
c_psi: 1.0
c_b1: 12.0
c_b2: 8.0
c_rate: 1.0
c_att: 6.0           # Table 2 (AT2FBC's 7.5 measured no better here: x IAE 8.47 vs 7.86)
alpha_fa: 100.0      # z, psi: k = 100 x 100 / 200 = 50 /s (gfdtsmc.yaml: 10, eps 30: 7.5 /s)
alpha_ua: 200.0      # roll/pitch: k = 200 x 200 / 400 = 100 /s, AT2FBC's k1_phi = k1_theta
beta_fa: 1.0
beta_ua: 1.0
eps_fa: 100.0        # (gfdtsmc.yaml: 30)
eps_ua: 200.0        # (gfdtsmc.yaml: 10); forward Euler of u: (eps + alpha) dt = 1.6 < 2
eta_fa: 2.0
eta_ua: 1.0
m_prime: 7
n_prime: 9
m_exp: 1
n_exp: 3
s_floor: 0.001
tilt_max: 0.12       # AT2FBC's (gfdtsmc.yaml: 0.5)
u1_min_g: 0.3
u1_max_g: 2.5
torque_max: 1.0
rate_max: 0.17       # AT2FBC's rate_max (gfdtsmc.yaml: 0, no bound)
ki_z: 0.5            # integrals of e_z, e_psi in s1, s2, as bc_bounded's: on s = 0, p^2 + p + 0.5
ki_psi: 0.5          # (gfdtsmc.yaml: 0): they remove the standing z and psi offsets
chi_max: 2.0         # m s, rad s: the standing s after the faults needs ki chi of ~0.1-0.15 (ours)
