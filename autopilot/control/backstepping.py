"""BC: the backstepping controller of the paper's ref. [1] (baseline of Tables 2-3).

Owns: a two-step backstepping law per channel in the form of Bouabdallah &
Siegwart, "Backstepping and sliding-mode techniques applied to an indoor micro
quadrotor", ICRA 2005, on the nominal model of Eq. (1), in an underactuated
cascade: the position loop gives U1 and roll/pitch setpoints, the attitude
loop the torques.

Per channel with x'' = f + b u, tracking error e = x - x_d (x_d from the
reference or the position loop) and gains (a1, a2):
  step 1: e2 = e' + a1 e  (velocity error against the virtual control x_d' - a1 e)
  step 2: V = e^2/2 + e2^2/2, V' = -a1 e^2 - a2 e2^2 for
          b u = x_d'' - f - (1 + a1 a2) e - (a1 + a2) e',
a closed loop p^2 + (a1 + a2) p + (1 + a1 a2).

Mapping of Table 2 (the paper does not say; our reading): alpha_1..6 are the
position gains and lambda_1..6 the attitude gains, odd index = step 1, even =
step 2: (alpha1, alpha2) x, (alpha3, alpha4) y, (alpha5, alpha6) z,
(lambda1, lambda2) phi, (lambda3, lambda4) theta, (lambda5, lambda6) psi. With
Table 2's values the position loops sit at -3.3 +- 0.6j rad/s and the attitude
loops at -16 and -52 rad/s: the time-scale separation a cascade needs.
Assumed: the attitude setpoints' derivatives are taken as zero (the attitude
loop is ~5x faster than the position loop); f is the nominal drag and Euler-rate
coupling of Eq. (1) (the gyroscopic rotor term needs rotor speeds: left out).
Position errors are in the heading frame (DESIGN 4). No integral action in
Table 2's form: a constant disturbance (a fault's torque bias) leaves a steady error.

Bounded variant (configs/controllers/bc_bounded.yaml; rate_max > 0): AT2FBC's envelope -
roll/pitch rate setpoints -lambda_step1 e within +-rate_max, tracked by a stiff rate loop
(rate_gain), and integrators on z and psi (ki_z, ki_psi), so that the comparison with
AT2FBC is between control laws, not between envelopes.

Frames NED/FRD. Units SI. Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from dataclasses import dataclass

from autopilot.control.common import (Integrator, Nominal, bounded_rate_accel, gain, thrust_and_tilt,
                                      tracking_errors, velocity_heading, wrap_pi)
from autopilot.topics import Wrench


def _g(param, doc):
    return gain(param, 0.0, 200.0, "1/s", doc)


@dataclass(frozen=True)
class BCGains:
    alpha1: float = _g("BC_ALPHA1", "x step-1 gain (Table 2: 2.8)")
    alpha2: float = _g("BC_ALPHA2", "x step-2 gain (Table 2: 3.75)")
    alpha3: float = _g("BC_ALPHA3", "y step-1 gain (Table 2: 2.8)")
    alpha4: float = _g("BC_ALPHA4", "y step-2 gain (Table 2: 3.75)")
    alpha5: float = _g("BC_ALPHA5", "z step-1 gain (Table 2: 2.8)")
    alpha6: float = _g("BC_ALPHA6", "z step-2 gain (Table 2: 3.75)")
    lambda1: float = _g("BC_LAMBDA1", "phi step-1 gain (Table 2: 15.94)")
    lambda2: float = _g("BC_LAMBDA2", "phi step-2 gain (Table 2: 52.42)")
    lambda3: float = _g("BC_LAMBDA3", "theta step-1 gain (Table 2: 15.94)")
    lambda4: float = _g("BC_LAMBDA4", "theta step-2 gain (Table 2: 52.42)")
    lambda5: float = _g("BC_LAMBDA5", "psi step-1 gain (Table 2: 15.94)")
    lambda6: float = _g("BC_LAMBDA6", "psi step-2 gain (Table 2: 52.42)")
    tilt_max: float = gain("BC_TILT_MAX", 0.05, 1.2, "rad", "roll/pitch setpoint limit (ours)")
    u1_min_g: float = gain("BC_U1_MIN_G", 0.0, 1.0, "", "U1 floor, fraction of nominal m g (ours)")
    rate_max: float = gain("BC_RATE_MAX", 0.0, 10.0, "rad/s",
                           "bounded variant: roll/pitch rate setpoint limit; 0 = Table 2's form", 0.0)
    rate_gain: float = gain("BC_RATE_GAIN", 0.0, 500.0, "1/s", "bounded variant: roll/pitch rate loop", 0.0)
    ki_z: float = gain("BC_KI_Z", 0.0, 5.0, "1/s", "integrator rate on the z error (0 = none)", 0.0)
    ki_psi: float = gain("BC_KI_PSI", 0.0, 5.0, "1/s", "integrator rate on the yaw error (0 = none)", 0.0)


def backstep(a1: float, a2: float, e: float, de: float) -> float:
    """b u + f - x_d'' of the two-step law: -(1 + a1 a2) e - (a1 + a2) e'."""
    return -(1.0 + a1 * a2) * e - (a1 + a2) * de


def attitude_torques(n: Nominal, att_sp, est, ref, accel) -> tuple[float, float, float]:
    """(U2, U3, U4) from angular-acceleration demands accel(i, e, de) per Euler axis.

    att_sp = (phi_d, theta_d); psi tracks ref.yaw_rad with its rate and
    acceleration. Adds back the nominal Euler-rate coupling and drag of Eq. (1).
    """
    ix, iy, iz = n.inertia_kg_m2
    kp, kq, kr = n.angular_drag_n_m_s_rad
    phi, theta, psi = est.euler_rad
    dphi, dtheta, dpsi = est.euler_rate_rad_s
    f_phi = (dtheta * dpsi * (iy - iz) - kp * dphi) / ix
    f_theta = (dphi * dpsi * (iz - ix) - kq * dtheta) / iy
    f_psi = (dphi * dtheta * (ix - iy) - kr * dpsi) / iz
    a_phi = accel(0, phi - att_sp[0], dphi)
    a_theta = accel(1, theta - att_sp[1], dtheta)
    a_psi = ref.yaw_acc_rad_s2 + accel(2, wrap_pi(psi - ref.yaw_rad), dpsi - ref.yaw_rate_rad_s)
    return ix * (a_phi - f_phi), iy * (a_theta - f_theta), iz * (a_psi - f_psi)


class Backstepping:
    name = "bc"
    tilt_setpoint = True        # diagnostics() has phi_d, theta_d

    def __init__(self, nominal: Nominal, gains: BCGains):
        self.nominal = nominal
        self._int_z, self._int_psi = Integrator(2.0), Integrator(1.0)     # m s, rad s
        self.set_gains(gains)
        self._last = {}

    def set_gains(self, gains: BCGains) -> None:
        self.gains = gains

    def reset(self) -> None:
        self._last = {}
        self._int_z.reset()
        self._int_psi.reset()

    def update(self, t_s, dt_s, est, ref) -> Wrench:
        g, n = self.gains, self.nominal
        m, grav = n.mass_kg, n.gravity_m_s2
        (ef, er, ez), (df, dr, dz), (af, ar, az) = tracking_errors(est, ref)
        wf, wr, wz = velocity_heading(est)
        k1, k2, k3 = (k / m for k in n.linear_drag_n_s_m)
        # f of x'' = f + b u is the nominal drag; gravity is handled by thrust_and_tilt.
        acc_f = af + k1 * wf + backstep(g.alpha1, g.alpha2, ef, df)
        acc_r = ar + k2 * wr + backstep(g.alpha3, g.alpha4, er, dr)
        acc_d = az + k3 * wz + backstep(g.alpha5, g.alpha6, ez, dz)
        if g.ki_z > 0.0:
            acc_d -= (1.0 + g.alpha5 * g.alpha6) * g.ki_z * self._int_z.step(ez, dt_s)
        u1, phi_d, theta_d = thrust_and_tilt(acc_f, acc_r, acc_d, m, grav, g.tilt_max, g.u1_min_g * m * grav)
        lam = ((g.lambda1, g.lambda2), (g.lambda3, g.lambda4), (g.lambda5, g.lambda6))
        yaw_int = self._int_psi.step(wrap_pi(est.euler_rad[2] - ref.yaw_rad), dt_s) if g.ki_psi > 0.0 else 0.0

        def accel(i, e, de):
            if i < 2 and g.rate_max > 0.0:
                return bounded_rate_accel(e, de, lam[i][0], g.rate_max, g.rate_gain)
            a = backstep(lam[i][0], lam[i][1], e, de)
            return a - (1.0 + lam[2][0] * lam[2][1]) * g.ki_psi * yaw_int if i == 2 else a

        u2, u3, u4 = attitude_torques(n, (phi_d, theta_d), est, ref, accel)
        self._last = {"phi_d": phi_d, "theta_d": theta_d, "acc_f": acc_f, "acc_r": acc_r}
        return Wrench(u1, u2, u3, u4)

    def adapt(self) -> None:
        """Nothing to defer: this controller's integrators step inside update()."""

    def diagnostics(self) -> dict[str, float]:
        return dict(self._last)

