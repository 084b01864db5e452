# The cascaded PID (autopilot/control/pid.py) with AT2FBC's envelope. Why: PX4's defaults (pid.yaml)
# let the attitude rate reach 3.8 rad/s, far more than the 0.02 N m of roll/pitch torque left after
# Task 1's faults can stop, and it drifts away; AT2FBC flies with a 0.12 rad tilt bound, a 0.17 rad/s
# rate bound and a stiff rate loop. Only those four values differ from pid.yaml.
pos_p_xy: 0.95       # PX4 MPC_XY_P
pos_p_z: 1.0         # PX4 MPC_Z_P
vel_max_xy: 5.0      # m/s
vel_max_z: 3.0       # m/s
vel_p_xy: 1.8        # PX4 MPC_XY_VEL_P_ACC
vel_i_xy: 0.4        # PX4 MPC_XY_VEL_I_ACC
vel_d_xy: 0.2        # PX4 MPC_XY_VEL_D_ACC
vel_p_z: 4.0         # PX4 MPC_Z_VEL_P_ACC
vel_i_z: 2.0         # PX4 MPC_Z_VEL_I_ACC
vel_d_z: 0.0         # PX4 MPC_Z_VEL_D_ACC
vel_i_lim: 5.0       # m/s^2
vel_d_lp: 5.0        # Hz (PX4 MPC_VELD_LP)
tilt_max: 0.12       # rad: AT2FBC's tilt_max (pid.yaml: 0.6)
u1_min_g: 0.1
att_p_rp: 7.5        # AT2FBC's c3 (pid.yaml: PX4's 6.5)
att_p_y: 2.8         # PX4 MC_YAW_P
rate_max_rp: 0.17    # rad/s: AT2FBC's rate_max (pid.yaml: PX4's 3.8)
rate_max_y: 3.5      # rad/s (PX4 MC_YAWRATE_MAX 200 deg/s)
rate_p_rp: 100.0     # 1/s: AT2FBC's k1_phi (pid.yaml: 20)
rate_i_rp: 20.0      # 1/s^2
rate_d_rp: 0.2       # dimensionless (angular-acceleration D)
rate_p_y: 10.0
rate_i_y: 10.0
rate_i_lim: 10.0     # rad/s^2
rate_d_lp: 30.0      # Hz (PX4 IMU_DGYRO_CUTOFF)
