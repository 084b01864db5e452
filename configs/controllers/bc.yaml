# Backstepping of the paper's ref. [1] (autopilot/control/backstepping.py), Table 2.
# alpha: position (x: 1, 2; y: 3, 4; z: 5, 6), lambda: attitude (phi: 1, 2;
# theta: 3, 4; psi: 5, 6); odd = step 1, even = step 2 (our reading of Table 2).
alpha1: 2.8
alpha2: 3.75
alpha3: 2.8
alpha4: 3.75
alpha5: 2.8
alpha6: 3.75
lambda1: 15.94
lambda2: 52.42
lambda3: 15.94
lambda4: 52.42
lambda5: 15.94
lambda6: 52.42
tilt_max: 0.15       # ours: with 0.5 rad a 1 m step saturates the 52 rad/s attitude loop and crashes
u1_min_g: 0.1        # ours
rate_max: 0.0        # Table 2's form: no rate bound (bc_bounded.yaml has AT2FBC's envelope)
rate_gain: 0.0
ki_z: 0.0            # no integral action (Table 2)
ki_psi: 0.0
