# BC with AT2FBC's envelope (autopilot/control/backstepping.py, bounded variant). Why: with
# Table 2's form no baseline bounds its attitude rate to what the 0.02 N m of roll/pitch torque
# left after Task 1's faults can stop, and every one drifts; AT2FBC alone had such bounds. This
# file gives BC the same ones, so Task 1 compares control laws, not envelopes.
alpha1: 1.0          # x: a slower position loop, poles -1 +- 1j (bc.yaml names each gain's role)
alpha2: 1.0
alpha3: 1.0          # y
alpha4: 1.0
alpha5: 2.8          # z: Table 2
alpha6: 3.75
lambda1: 7.5         # phi: angle -> rate setpoint gain, as AT2FBC's c3 = 7.5
lambda2: 52.42       # (unused by the bounded roll/pitch loops)
lambda3: 7.5         # theta
lambda4: 52.42
lambda5: 15.94       # psi: Table 2
lambda6: 52.42
tilt_max: 0.12       # AT2FBC's tilt_max
u1_min_g: 0.1
rate_max: 0.17       # AT2FBC's rate_max
rate_gain: 100.0     # AT2FBC's k1_phi = k1_theta
ki_z: 0.5            # integrators: AT2FBC's adaptive terms remove z and psi offsets; so do these
ki_psi: 0.5
