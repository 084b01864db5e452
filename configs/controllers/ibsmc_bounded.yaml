# IBSMC (autopilot/control/ibsmc.py) with AT2FBC's envelope. Why: in Table 2's form (ibsmc.yaml) the
# attitude loop asks for rates that the 0.02 N m of roll/pitch torque left after Task 1's faults cannot
# stop, and the vehicle crashes; AT2FBC flies with a 0.12 rad tilt bound, a 0.17 rad/s rate bound and a
# 100/s rate loop. Within those bounds Table 2's position gains limit-cycle (x IAE 64 healthy, in-process,
# truth), so x and y take a quarter of them (xy_scale; z keeps Table 2's). Changed from ibsmc.yaml:
k_pos: 3.0           # K1 (integral gain)
k_att: 0.0           # K2: no attitude integral (it winds up against the rate bound; ibsmc.yaml: 0.9)
a_pos: 1.5           # A1 (surface slope)
a_att: 7.5           # A2: AT2FBC's c3 (ibsmc.yaml: 9)
eps_pos: 10.0        # eps1
eps_att: 0.2         # eps2: within the ~0.5 rad/s^2 left after the faults (ibsmc.yaml: 2)
q_pos: 5.0           # Q1
q_att: 100.0         # Q2: AT2FBC's rate loop (ibsmc.yaml: 50)
phi_pos: 10.0        # ours: boundary layer of sat(s/phi), m/s (eps1/phi = 1 /s; a thinner
                     # layer turns the position loop into a +-tilt_max relay that limit-cycles)
phi_att: 0.1         # ours: rad/s
chi_max_pos: 0.3     # ours: anti-windup, m s (K1 chi <= 0.9 m/s^2)
chi_max_att: 0.5     # ours: rad s
tilt_max: 0.12       # AT2FBC's (ibsmc.yaml: 0.3)
u1_min_g: 0.1        # ours
rate_max: 0.17       # AT2FBC's rate_max (ibsmc.yaml: 0, no bound)
xy_scale: 0.25       # x/y position gains x 0.25 (ibsmc.yaml: 1)
