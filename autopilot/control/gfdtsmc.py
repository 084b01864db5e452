"""GFDTSMC: global fast dynamic terminal sliding mode, the paper's ref. [64] (baseline of Tables 2-3).

Owns: the controller in the form of Xiong & Zhang, "Global fast dynamic terminal
sliding mode control for a quadrotor UAV", ISA Transactions 66 (2017) 233-240:
fully actuated channels (1 = z, 2 = psi) and underactuated ones with coupled
surfaces (3 = x/theta, 4 = y/phi), as Table 2's c1..c8 show.
  s1 = e_z' + c_z e_z,                 s2 = e_psi' + c_psi e_psi,
  s3 = c1 e_f' + c2 e_f + c3 theta' + c4 theta,
  s4 = c5 e_r' + c6 e_r + c7 phi'   + c8 phi,
each with s_i' = F_i + G_i u_i (F, G from the nominal model, Eq. 1). A global
fast terminal sliding variable (Yu & Man 2002) on top:
  sigma_i = s_i' + alpha_i s_i + beta_i |s_i|^(m'/n') sgn(s_i),
and the DYNAMIC law (the control's derivative is designed, which removes the
switching from u itself):
  sigma_i' = -eps_i sigma_i - eta_i |sigma_i|^(m/n) sgn(sigma_i)
  => u_i' = (-eps_i sigma_i - eta_i |sigma_i|^(m/n) sgn - alpha_i s_i'
             - beta_i (m'/n') |s_i|^(m'/n' - 1) s_i') / G_i,
neglecting F_i' (unknown); u_i is integrated (forward Euler) from hover.
Table 2 mapping: c_z = c_psi = beta1 = beta2 = c3 = c7 = 1; beta3 = beta4 =
eta3 = eta4 = 1; eps1 = eps2 = 30, eta1 = eta2 = 2; alpha1..4 = eps3 = eps4 =
10; m'/n' = 7/9 and m/n = 1/3 for every i; c4 = c8 = 6; c1 = 12 m/(U1 ...),
c2 = 8 m/(U1 ...), c5, c6 likewise: these are 12/b and 8/b with b the current
input gain of the position channel, which puts the sliding dynamics at
(p + 2)^3 whatever the thrust. Here b is taken in NED and the heading frame
(b_x = -(U1/m) cos phi cos theta, b_y = (U1/m) cos phi; DESIGN 4), so c1, c2
come out negative and c5, c6 positive; the numerators 12 and 8 are the
parameters. |s|^(m'/n' - 1) is evaluated with |s| floored at s_floor (ours)
to keep it finite at s = 0; U1 is clamped and the position parts of s3, s4 are
clipped to +-c4 tilt_max as the implicit tilt bound (as in at2fbc.py).
For small signals the dynamic law is a lag 1/(eps + alpha) on the static law
u = -(F + k s)/G with k = eps alpha/(eps + alpha); since s' is the model's, an
unmodelled force leaves a standing s (no integral action).
Bounded variant (configs/controllers/gfdtsmc_bounded.yaml; rate_max > 0 and/or
ki_z, ki_psi > 0; Table 2's form bit for bit when all are 0): the implicit rate
setpoint r = -(c1 e_f' + c2 e_f + c4 theta)/c3 (its position part as tilt-clipped)
is clipped to +-rate_max (AT2FBC's envelope), so s3 = c3 (theta' - r) and r drops
out of s3' while clipped (phi alike); s1, s2 gain ki chi, chi the integral of
e_z, e_psi clamped to +-chi_max.

Frames NED/FRD. Units SI. Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.control.common import Nominal, gain, tracking_errors, velocity_heading, wrap_pi
from autopilot.topics import Wrench


@dataclass(frozen=True)
class GFDTSMCGains:
    c_z: float = gain("GF_CZ", 0.01, 20.0, "1/s", "c_z of s1 (Table 2: 1)")
    c_psi: float = gain("GF_CPSI", 0.01, 20.0, "1/s", "c_psi of s2 (Table 2: 1)")
    c_b1: float = gain("GF_CB1", 0.0, 100.0, "1/s^2", "c1 b = c5 b: numerator of c1, c5 (Table 2: 12)")
    c_b2: float = gain("GF_CB2", 0.0, 100.0, "1/s^3", "c2 b = c6 b: numerator of c2, c6 (Table 2: 8)")
    c_rate: float = gain("GF_C3", 0.01, 10.0, "", "c3 = c7 on theta', phi' (Table 2: 1)")
    c_att: float = gain("GF_C4", 0.01, 50.0, "1/s", "c4 = c8 on theta, phi (Table 2: 6)")
    alpha_fa: float = gain("GF_ALPHA12", 0.0, 500.0, "1/s", "alpha1, alpha2 (z, psi) (Table 2: 10)")
    alpha_ua: float = gain("GF_ALPHA34", 0.0, 500.0, "1/s", "alpha3, alpha4 (x, y) (Table 2: 10)")
    beta_fa: float = gain("GF_BETA12", 0.0, 100.0, "", "beta1, beta2 terminal gains (Table 2: 1)")
    beta_ua: float = gain("GF_BETA34", 0.0, 100.0, "", "beta3, beta4 terminal gains (Table 2: 1)")
    eps_fa: float = gain("GF_EPS12", 0.0, 500.0, "1/s", "eps1, eps2 reaching rates (Table 2: 30)")
    eps_ua: float = gain("GF_EPS34", 0.0, 500.0, "1/s", "eps3, eps4 reaching rates (Table 2: 10)")
    eta_fa: float = gain("GF_ETA12", 0.0, 100.0, "", "eta1, eta2 terminal reaching gains (Table 2: 2)")
    eta_ua: float = gain("GF_ETA34", 0.0, 100.0, "", "eta3, eta4 terminal reaching gains (Table 2: 1)")
    m_prime: int = gain("GF_MPRIME", 1, 99, "", "m' of the surface exponent m'/n' (Table 2: 7)")
    n_prime: int = gain("GF_NPRIME", 1, 99, "", "n' of the surface exponent m'/n' (Table 2: 9)")
    m_exp: int = gain("GF_M", 1, 99, "", "m of the reaching exponent m/n (Table 2: 1)")
    n_exp: int = gain("GF_N", 1, 99, "", "n of the reaching exponent m/n (Table 2: 3)")
    s_floor: float = gain("GF_S_FLOOR", 1e-6, 1.0, "", "floor of |s| in |s|^(m'/n'-1) (ours)")
    tilt_max: float = gain("GF_TILT_MAX", 0.05, 1.2, "rad", "implicit roll/pitch bound (ours)")
    u1_min_g: float = gain("GF_U1_MIN_G", 0.0, 1.0, "", "U1 floor, fraction of nominal m g (ours)")
    u1_max_g: float = gain("GF_U1_MAX_G", 1.0, 4.0, "", "U1 ceiling, fraction of nominal m g (ours)")
    torque_max: float = gain("GF_TORQUE_MAX", 0.01, 10.0, "N m", "clamp of the integrated U2..U4 (ours)")
    rate_max: float = gain("GF_RATE_MAX", 0.0, 10.0, "rad/s",
                           "bounded variant: roll/pitch implicit rate-setpoint limit; 0 = Table 2's form", 0.0)
    ki_z: float = gain("GF_KI_Z", 0.0, 10.0, "1/s^2",
                       "bounded variant: integral of e_z in s1; 0 = Table 2's form", 0.0)
    ki_psi: float = gain("GF_KI_PSI", 0.0, 10.0, "1/s^2",
                         "bounded variant: integral of e_psi in s2; 0 = Table 2's form", 0.0)
    chi_max: float = gain("GF_CHI_MAX", 0.0, 100.0, "m s | rad s",
                          "bounded variant: clamp of those integrals (anti-windup; 0 holds them at 0)", 2.0)

    def __post_init__(self):
        if self.m_prime >= self.n_prime or self.m_exp >= self.n_exp:
            raise ValueError("GFDTSMC: need m' < n' and m < n (fractional powers below 1)")


def _sig(x: float, p: float) -> float:
    """|x|^p sgn(x)."""
    return math.copysign(abs(x) ** p, x)


class GFDTSMC:
    name = "gfdtsmc"
    tilt_setpoint = False       # not in diagnostics()

    def __init__(self, nominal: Nominal, gains: GFDTSMCGains):
        self.nominal = nominal
        self.set_gains(gains)
        self.reset()

    def set_gains(self, gains: GFDTSMCGains) -> None:
        self.gains = gains

    def reset(self) -> None:
        n = self.nominal
        self._u = [n.mass_kg * n.gravity_m_s2, 0.0, 0.0, 0.0]
        self._s = [0.0] * 4
        self._sigma = [0.0] * 4
        self._chi = [0.0, 0.0]      # integrals of e_z, e_psi (bounded variant)

    def update(self, t_s, dt_s, est, ref) -> Wrench:
        g, n = self.gains, self.nominal
        m, grav = n.mass_kg, n.gravity_m_s2
        ix, iy, iz = n.inertia_kg_m2
        kp, kq, kr = n.angular_drag_n_m_s_rad
        k1, k2, k3 = (k / m for k in n.linear_drag_n_s_m)
        (ef, er, ez), (df, dr, dz), (af, ar, az) = tracking_errors(est, ref)
        wf, wr, wz = velocity_heading(est)
        phi, theta, psi = est.euler_rad
        dphi, dtheta, dpsi = est.euler_rate_rad_s
        u1, u2, u3, u4 = self._u
        cphi, ctheta = math.cos(phi), math.cos(theta)
        # Coupled-surface coefficients 12/b, 8/b with the current input gains (NED signs).
        bx = -u1 / m * cphi * ctheta
        by = u1 / m * cphi
        c1, c2, c5, c6 = g.c_b1 / bx, g.c_b2 / bx, g.c_b1 / by, g.c_b2 / by
        c3 = c7 = g.c_rate
        c4 = c8 = g.c_att
        epsi = wrap_pi(psi - ref.yaw_rad)
        depsi = dpsi - ref.yaw_rate_rad_s
        f_phi = (dtheta * dpsi * (iy - iz) - kp * dphi) / ix
        f_theta = (dphi * dpsi * (iz - ix) - kq * dtheta) / iy
        f_psi = (dphi * dtheta * (ix - iy) - kr * dpsi) / iz
        a_f = -u1 / m * cphi * math.sin(theta) - k1 * wf
        a_r = u1 / m * math.sin(phi) - k2 * wr
        a_d = grav - u1 / m * cphi * ctheta - k3 * wz
        pt, free_t = self._bounded(c1 * df + c2 * ef, c4 * g.tilt_max)
        pp, free_p = self._bounded(c5 * dr + c6 * er, c8 * g.tilt_max)
        s = [dz + g.c_z * ez, depsi + g.c_psi * epsi,
             pt + c3 * dtheta + c4 * theta, pp + c7 * dphi + c8 * phi]
        ds = [a_d - az + g.c_z * dz,
              u4 / iz + f_psi - ref.yaw_acc_rad_s2 + g.c_psi * depsi,
              (c1 * (a_f - af) + c2 * df if free_t else 0.0) + c3 * (u3 / iy + f_theta) + c4 * dtheta,
              (c5 * (a_r - ar) + c6 * dr if free_p else 0.0) + c7 * (u2 / ix + f_phi) + c8 * dphi]
        if g.ki_z > 0.0 or g.ki_psi > 0.0:
            self._integral_surfaces(s, ds, ez, epsi, dt_s)
        if g.rate_max > 0.0:
            # s3 = c3 (theta' - r), r = -(pt + c4 theta) / c3 the implicit rate setpoint:
            # within +-rate_max as written above; clipped, r is constant and drops out of s3'.
            for i, part, c_r, c_a, angle, rate, acc in ((2, pt, c3, c4, theta, dtheta, u3 / iy + f_theta),
                                                        (3, pp, c7, c8, phi, dphi, u2 / ix + f_phi)):
                r = -(part + c_a * angle) / c_r
                if not -g.rate_max < r < g.rate_max:
                    s[i] = c_r * (rate - math.copysign(g.rate_max, r))
                    ds[i] = c_r * acc
        gain_u = (-cphi * ctheta / m, 1.0 / iz, c3 / iy, c7 / ix)
        alpha = (g.alpha_fa, g.alpha_fa, g.alpha_ua, g.alpha_ua)
        beta = (g.beta_fa, g.beta_fa, g.beta_ua, g.beta_ua)
        eps = (g.eps_fa, g.eps_fa, g.eps_ua, g.eps_ua)
        eta = (g.eta_fa, g.eta_fa, g.eta_ua, g.eta_ua)
        ps = g.m_prime / g.n_prime
        pr = g.m_exp / g.n_exp
        du = []
        for i in range(4):
            sig = ds[i] + alpha[i] * s[i] + beta[i] * _sig(s[i], ps)
            self._sigma[i] = sig
            grad = alpha[i] + beta[i] * ps * max(abs(s[i]), g.s_floor) ** (ps - 1.0)
            du.append((-eps[i] * sig - eta[i] * _sig(sig, pr) - grad * ds[i]) / gain_u[i])
        self._s = list(s)
        mg = m * grav
        tmax = g.torque_max
        u1 = min(max(u1 + dt_s * du[0], g.u1_min_g * mg), g.u1_max_g * mg)
        u4 = min(max(u4 + dt_s * du[1], -tmax), tmax)
        u3 = min(max(u3 + dt_s * du[2], -tmax), tmax)
        u2 = min(max(u2 + dt_s * du[3], -tmax), tmax)
        self._u = [u1, u2, u3, u4]
        return Wrench(u1, u2, u3, u4)

    def _integral_surfaces(self, s, ds, ez: float, epsi: float, dt_s: float) -> None:
        """s1 += ki_z chi_z, s2 += ki_psi chi_psi (chi: clamped integrals of e_z, e_psi), and
        their derivatives ki e (while the clamp holds chi, its derivative is zero)."""
        g, lim = self.gains, self.gains.chi_max
        for i, e, ki in ((0, ez, g.ki_z), (1, epsi, g.ki_psi)):
            if ki > 0.0:
                chi = self._chi[i] + e * dt_s
                held = not -lim < chi < lim
                self._chi[i] = math.copysign(lim, chi) if held else chi
                s[i] += ki * self._chi[i]
                ds[i] += 0.0 if held else ki * e

    @staticmethod
    def _bounded(x: float, lim: float):
        if x > lim:
            return lim, False
        if x < -lim:
            return -lim, False
        return x, True

    def adapt(self) -> None:
        """Nothing to defer: this controller's integrators step inside update()."""

    def diagnostics(self) -> dict[str, float]:
        names = ("z", "psi", "theta", "phi")
        out = {f"s_{a}": v for a, v in zip(names, self._s)}
        out.update({f"sigma_{a}": v for a, v in zip(names, self._sigma)})
        return out
