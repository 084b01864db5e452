"""PID: a cascaded position -> velocity -> attitude -> rate controller like PX4's (the industry reference).

Owns: the structure of PX4's mc_pos_control (PositionControl: P on position,
PID on velocity giving an acceleration setpoint, thrust vector with tilt
limit), mc_att_control (P on attitude error giving rate setpoints) and
mc_rate_control (PID on body rates giving torques), written for this vehicle:
- position P (PX4 MPC_XY_P 0.95, MPC_Z_P 1.0) plus the reference velocity,
  limited to vel_max_xy / vel_max_z;
- velocity PID (PX4 MPC_XY_VEL_P/I/D_ACC 1.8/0.4/0.2, MPC_Z_VEL_P/I/D_ACC
  4/2/0) plus the reference acceleration; its output is an acceleration
  setpoint in the heading frame, turned into U1 and roll/pitch setpoints with
  the tilt limit (PX4 MPC_TILTMAX_AIR); the integrator is clamped (anti-windup);
- attitude P on the Euler errors (PX4 MC_ROLL_P/MC_PITCH_P 6.5, MC_YAW_P 2.8)
  plus the yaw-rate reference, mapped to body-rate setpoints;
- rate PID with outputs in angular acceleration (PX4's are normalised torques
  whose scale depends on the airframe; ours are 1/s, 1/s^2 and dimensionless so
  the loop does not depend on it): torque = I alpha + omega x I omega. The
  default rate loop crosses over near 20 rad/s, under the 50 rad/s motor lag.
The D terms act on the measured signal's derivative (no kick on setpoint
steps), low-pass filtered (PX4 MPC_VELD_LP / IMU_DGYRO_CUTOFF idea).

Frames NED/FRD, heading frame for the position loops. Units SI.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from mqshared.rotations import body_rates_from_euler_rates
from autopilot.control.common import Nominal, gain, thrust_and_tilt, tracking_errors, velocity_heading, wrap_pi
from autopilot.topics import Wrench


@dataclass(frozen=True)
class PIDGains:
    pos_p_xy: float = gain("PID_POS_P_XY", 0.0, 10.0, "1/s", "position P, horizontal (PX4 MPC_XY_P)")
    pos_p_z: float = gain("PID_POS_P_Z", 0.0, 10.0, "1/s", "position P, vertical (PX4 MPC_Z_P)")
    vel_max_xy: float = gain("PID_VEL_MAX_XY", 0.1, 20.0, "m/s", "horizontal velocity setpoint limit")
    vel_max_z: float = gain("PID_VEL_MAX_Z", 0.1, 10.0, "m/s", "vertical velocity setpoint limit")
    vel_p_xy: float = gain("PID_VEL_P_XY", 0.0, 20.0, "1/s", "velocity P, horizontal (PX4 MPC_XY_VEL_P_ACC)")
    vel_i_xy: float = gain("PID_VEL_I_XY", 0.0, 20.0, "1/s^2", "velocity I, horizontal (PX4 MPC_XY_VEL_I_ACC)")
    vel_d_xy: float = gain("PID_VEL_D_XY", 0.0, 5.0, "", "velocity D, horizontal (PX4 MPC_XY_VEL_D_ACC)")
    vel_p_z: float = gain("PID_VEL_P_Z", 0.0, 20.0, "1/s", "velocity P, vertical (PX4 MPC_Z_VEL_P_ACC)")
    vel_i_z: float = gain("PID_VEL_I_Z", 0.0, 20.0, "1/s^2", "velocity I, vertical (PX4 MPC_Z_VEL_I_ACC)")
    vel_d_z: float = gain("PID_VEL_D_Z", 0.0, 5.0, "", "velocity D, vertical (PX4 MPC_Z_VEL_D_ACC)")
    vel_i_lim: float = gain("PID_VEL_I_LIM", 0.0, 20.0, "m/s^2", "velocity integrator clamp")
    vel_d_lp: float = gain("PID_VEL_D_LP", 0.5, 100.0, "Hz", "low-pass on the velocity D term")
    tilt_max: float = gain("PID_TILT_MAX", 0.05, 1.2, "rad", "tilt limit (PX4 MPC_TILTMAX_AIR)")
    u1_min_g: float = gain("PID_U1_MIN_G", 0.0, 1.0, "", "U1 floor, fraction of nominal m g")
    att_p_rp: float = gain("PID_ATT_P_RP", 0.0, 30.0, "1/s", "attitude P roll/pitch (PX4 MC_ROLL_P)")
    att_p_y: float = gain("PID_ATT_P_Y", 0.0, 30.0, "1/s", "attitude P yaw (PX4 MC_YAW_P)")
    rate_max_rp: float = gain("PID_RATE_MAX_RP", 0.1, 20.0, "rad/s", "roll/pitch rate setpoint limit")
    rate_max_y: float = gain("PID_RATE_MAX_Y", 0.1, 20.0, "rad/s", "yaw rate setpoint limit")
    rate_p_rp: float = gain("PID_RATE_P_RP", 0.0, 200.0, "1/s", "rate P roll/pitch")
    rate_i_rp: float = gain("PID_RATE_I_RP", 0.0, 500.0, "1/s^2", "rate I roll/pitch")
    rate_d_rp: float = gain("PID_RATE_D_RP", 0.0, 5.0, "", "rate D roll/pitch")
    rate_p_y: float = gain("PID_RATE_P_Y", 0.0, 200.0, "1/s", "rate P yaw")
    rate_i_y: float = gain("PID_RATE_I_Y", 0.0, 500.0, "1/s^2", "rate I yaw")
    rate_i_lim: float = gain("PID_RATE_I_LIM", 0.0, 100.0, "rad/s^2", "rate integrator clamp")
    rate_d_lp: float = gain("PID_RATE_D_LP", 1.0, 200.0, "Hz", "low-pass on the rate D term")


def _clamp(x: float, lim: float) -> float:
    return lim if x > lim else -lim if x < -lim else x


class CascadedPID:
    name = "pid"
    tilt_setpoint = True        # diagnostics() has phi_d, theta_d

    def __init__(self, nominal: Nominal, gains: PIDGains):
        self.nominal = nominal
        self.set_gains(gains)
        self.reset()

    def set_gains(self, gains: PIDGains) -> None:
        self.gains = gains

    def reset(self) -> None:
        self._vi = [0.0, 0.0, 0.0]
        self._ri = [0.0, 0.0, 0.0]
        self._vprev = None
        self._vd = [0.0, 0.0, 0.0]
        self._wprev = None
        self._wd = [0.0, 0.0, 0.0]
        self._last = {}

    def _lowpass_diff(self, prev, now, state, hz, dt):
        """Filtered derivative of ``now`` (first-order low-pass at ``hz``)."""
        if prev is None:
            return state
        a = dt / (dt + 1.0 / (2.0 * math.pi * hz))
        return [s + a * ((x - p) / dt - s) for s, x, p in zip(state, now, prev)]

    def update(self, t_s, dt_s, est, ref) -> Wrench:
        g, n = self.gains, self.nominal
        m, grav = n.mass_kg, n.gravity_m_s2
        e, _, a_ref = tracking_errors(est, ref)
        v = velocity_heading(est)
        psi = est.euler_rad[2]
        c, s = math.cos(psi), math.sin(psi)
        rv = ref.v_W_m_s
        v_ref = (c * rv[0] + s * rv[1], -s * rv[0] + c * rv[1], rv[2])
        sp = [v_ref[0] - g.pos_p_xy * e[0], v_ref[1] - g.pos_p_xy * e[1], v_ref[2] - g.pos_p_z * e[2]]
        h = math.hypot(sp[0], sp[1])
        if h > g.vel_max_xy:
            sp[0], sp[1] = sp[0] * g.vel_max_xy / h, sp[1] * g.vel_max_xy / h
        sp[2] = _clamp(sp[2], g.vel_max_z)
        self._vd = self._lowpass_diff(self._vprev, v, self._vd, g.vel_d_lp, dt_s)
        self._vprev = v
        kp = (g.vel_p_xy, g.vel_p_xy, g.vel_p_z)
        ki = (g.vel_i_xy, g.vel_i_xy, g.vel_i_z)
        kd = (g.vel_d_xy, g.vel_d_xy, g.vel_d_z)
        acc = []
        for i in range(3):
            err = sp[i] - v[i]
            self._vi[i] = _clamp(self._vi[i] + ki[i] * err * dt_s, g.vel_i_lim)
            acc.append(a_ref[i] + kp[i] * err + self._vi[i] - kd[i] * self._vd[i])
        u1, phi_d, theta_d = thrust_and_tilt(acc[0], acc[1], acc[2], m, grav, g.tilt_max, g.u1_min_g * m * grav)
        phi, theta, _ = est.euler_rad
        deul = (_clamp(g.att_p_rp * (phi_d - phi), g.rate_max_rp),
                _clamp(g.att_p_rp * (theta_d - theta), g.rate_max_rp),
                _clamp(g.att_p_y * wrap_pi(ref.yaw_rad - psi) + ref.yaw_rate_rad_s, g.rate_max_y))
        w_sp = body_rates_from_euler_rates(est.euler_rad, deul)
        w = est.omega_B_rad_s
        self._wd = self._lowpass_diff(self._wprev, w, self._wd, g.rate_d_lp, dt_s)
        self._wprev = w
        rp = (g.rate_p_rp, g.rate_p_rp, g.rate_p_y)
        ri = (g.rate_i_rp, g.rate_i_rp, g.rate_i_y)
        rd = (g.rate_d_rp, g.rate_d_rp, 0.0)
        alpha = []
        for i in range(3):
            err = w_sp[i] - w[i]
            self._ri[i] = _clamp(self._ri[i] + ri[i] * err * dt_s, g.rate_i_lim)
            alpha.append(rp[i] * err + self._ri[i] - rd[i] * self._wd[i])
        ix, iy, iz = n.inertia_kg_m2
        p, q, r = w
        # Euler's equation: torque = I alpha + omega x (I omega).
        u2 = ix * alpha[0] + (iz - iy) * q * r
        u3 = iy * alpha[1] + (ix - iz) * r * p
        u4 = iz * alpha[2] + (iy - ix) * p * q
        self._last = {"phi_d": phi_d, "theta_d": theta_d, "vi_f": self._vi[0], "vi_r": self._vi[1],
                      "vi_d": self._vi[2], "ri_p": self._ri[0], "ri_q": self._ri[1], "ri_r": self._ri[2]}
        return Wrench(u1, u2, u3, u4)

    def adapt(self) -> None:
        """Nothing to defer: this controller's integrators step inside update()."""

    def diagnostics(self) -> dict[str, float]:
        return dict(self._last)
