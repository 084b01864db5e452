# Integral backstepping sliding mode of the paper's ref. [19] (autopilot/control/ibsmc.py), Table 2.
k_pos: 3.0           # K1 (integral gain)
k_att: 0.9           # K2 (integral gain)
a_pos: 1.5           # A1 (surface slope)
a_att: 9.0           # A2 (surface slope; the table prints "K2 = 9 I6", read as A2)
eps_pos: 10.0        # eps1
eps_att: 2.0         # eps2
q_pos: 5.0           # Q1
q_att: 50.0          # Q2
phi_pos: 10.0        # ours: boundary layer of sat(s/phi), m/s (eps1/phi = 1 /s; a thinner
                     # layer turns the position loop into a +-tilt_max relay that limit-cycles)
phi_att: 0.1         # ours: rad/s
chi_max_pos: 0.3     # ours: anti-windup, m s (K1 chi <= 0.9 m/s^2)
chi_max_att: 0.5     # ours: rad s
tilt_max: 0.3        # ours
u1_min_g: 0.1        # ours
rate_max: 0.0        # Table 2's form: no rate bound (ibsmc_bounded.yaml has AT2FBC's envelope)
xy_scale: 1.0        # Table 2's position gains on x and y as on z
