"""IBSMC: integral backstepping sliding-mode control, the paper's ref. [19] (baseline of Tables 2-3).

Owns: the integral backstepping SMC in the standard form of Jia, Yu, Mei,
Chen, Shen, Ai, "Integral backstepping sliding mode control for quadrotor
helicopter under external uncertain disturbances", Aerospace Science and
Technology 68 (2017) 299-307, on the nominal model, in an underactuated
cascade (position -> U1 and roll/pitch setpoints -> torques).

Per channel x'' = f + b u, e = x - x_d, chi = integral of e:
  step 1 (integral backstepping): the virtual velocity x_d' - A e - K chi makes
          e2 = e' + A e + K chi the velocity error,
  sliding surface:                s = e2 (integral sliding surface),
  exponential reaching law:       s' = -eps sat(s / phi) - Q s,
  so b u = x_d'' - f - A e' - K e - eps sat(s / phi) - Q s.
On s = 0: p^2 + A p + K.
Mapping of Table 2 (the paper does not reprint the law; our reading): subsystem
1 = position (x, y, z), 2 = attitude (phi, theta, psi); A_j the proportional
gain of the surface (A1 = 1.5, A2 = 9; Table 2's "K2 = 9 I6" read as A2; A is
6x6 because it acts on e and chi of three channels), K_j the integral gain (K1 = 3,
K2 = 0.9), eps_j the switching gains (eps1 = 10 m/s^2, eps2 = 2 rad/s^2), Q_j
the reaching rates (Q1 = 5, Q2 = 50 1/s). With these, the position surface has
p^2 + 1.5 p + 3 (1.7 rad/s, damping 0.43) and the attitude one p^2 + 9 p + 0.9
(-8.9 and -0.1 rad/s): the attitude loop is 5x faster, as a cascade needs.
(Reading A as both slope and integral gain gives an attitude pole near -1 rad/s,
slower than the position loop, and the cascade oscillates.) sign(s) is
replaced by sat(s/phi) with a boundary layer phi (ours, exposed) so the
discrete 250 Hz loop does not chatter without bound; a smaller phi chatters
more, as in the paper's Fig. 9. chi is clamped (anti-windup, ours).
Assumed as in bc: attitude setpoint derivatives zero, nominal drag and
Euler-rate coupling in f, heading-frame position errors.
Bounded variant (configs/controllers/ibsmc_bounded.yaml; rate_max > 0): on roll and
pitch the surface's virtual rate -A e - K chi is clipped to +-rate_max (AT2FBC's
envelope), so s = e' minus that bounded rate; the law is unchanged while unclipped.
The horizontal channels may then take gentler position gains than z (xy_scale).

Frames NED/FRD. Units SI. Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from dataclasses import dataclass

from autopilot.control.backstepping import attitude_torques
from autopilot.control.common import Nominal, gain, thrust_and_tilt, tracking_errors, velocity_heading
from autopilot.topics import Wrench


@dataclass(frozen=True)
class IBSMCGains:
    k_pos: float = gain("IB_K1", 0.0, 100.0, "1/s", "K1, position integral gain (Table 2: 3)")
    k_att: float = gain("IB_K2", 0.0, 100.0, "1/s", "K2, attitude integral gain (Table 2: 0.9)")
    a_pos: float = gain("IB_A1", 0.0, 100.0, "1/s", "A1, position surface slope (Table 2: 1.5)")
    a_att: float = gain("IB_A2", 0.0, 100.0, "1/s", "A2, attitude surface slope (Table 2: 9)")
    eps_pos: float = gain("IB_EPS1", 0.0, 50.0, "m/s^2", "eps1, position switching gain (Table 2: 10)")
    eps_att: float = gain("IB_EPS2", 0.0, 100.0, "rad/s^2", "eps2, attitude switching gain (Table 2: 2)")
    q_pos: float = gain("IB_Q1", 0.0, 200.0, "1/s", "Q1, position reaching rate (Table 2: 5)")
    q_att: float = gain("IB_Q2", 0.0, 500.0, "1/s", "Q2, attitude reaching rate (Table 2: 50)")
    phi_pos: float = gain("IB_PHI1", 1e-4, 10.0, "m/s", "boundary layer of sat(s) in position (ours)")
    phi_att: float = gain("IB_PHI2", 1e-4, 10.0, "rad/s", "boundary layer of sat(s) in attitude (ours)")
    chi_max_pos: float = gain("IB_CHI1_MAX", 0.0, 100.0, "m s", "clamp of the position error integral")
    chi_max_att: float = gain("IB_CHI2_MAX", 0.0, 10.0, "rad s", "clamp of the attitude error integral")
    tilt_max: float = gain("IB_TILT_MAX", 0.05, 1.2, "rad", "roll/pitch setpoint limit (ours)")
    u1_min_g: float = gain("IB_U1_MIN_G", 0.0, 1.0, "", "U1 floor, fraction of nominal m g (ours)")
    rate_max: float = gain("IB_RATE_MAX", 0.0, 10.0, "rad/s",
                           "bounded variant: roll/pitch virtual-rate limit; 0 = Table 2's form", 0.0)
    xy_scale: float = gain("IB_XY_SCALE", 0.01, 1.0, "",
                           "bounded variant: x/y position gains K1, A1, eps1, Q1 times this (z keeps them)", 1.0)


def _sat(x: float) -> float:
    return 1.0 if x > 1.0 else -1.0 if x < -1.0 else x


def _clamp(x: float, lim: float) -> float:
    return lim if x > lim else -lim if x < -lim else x


class IBSMC:
    name = "ibsmc"
    tilt_setpoint = False       # not in diagnostics()

    def __init__(self, nominal: Nominal, gains: IBSMCGains):
        self.nominal = nominal
        self.set_gains(gains)
        self.reset()

    def set_gains(self, gains: IBSMCGains) -> None:
        self.gains = gains

    def reset(self) -> None:
        self._chi = [0.0] * 6
        self._s = [0.0] * 6

    def _law(self, i, e, de, dt, k, a, eps, q, phi, chi_max, rate_max=0.0) -> float:
        """-A e' - K e - eps sat(s/phi) - Q s for channel i, s = e' + A e + K chi;
        with rate_max > 0 the virtual rate -(A e + K chi) is clipped and, while it is,
        its derivative -A e' - K e drops out."""
        self._chi[i] = _clamp(self._chi[i] + e * dt, chi_max)
        virtual = -(a * e + k * self._chi[i])
        if rate_max > 0.0 and not -rate_max < virtual < rate_max:
            s = de - _clamp(virtual, rate_max)
            self._s[i] = s
            return -eps * _sat(s / phi) - q * s
        s = de + a * e + k * self._chi[i]            # Table 2's form, as written there
        self._s[i] = s
        return -a * de - k * e - eps * _sat(s / phi) - q * s

    def update(self, t_s, dt_s, est, ref) -> Wrench:
        g, n = self.gains, self.nominal
        m, grav = n.mass_kg, n.gravity_m_s2
        e, de, a_ref = tracking_errors(est, ref)
        v = velocity_heading(est)
        xy = g.xy_scale
        acc = [a_ref[i] + n.linear_drag_n_s_m[i] / m * v[i]
               + self._law(i, e[i], de[i], dt_s, *((g.k_pos, g.a_pos, g.eps_pos, g.q_pos) if i == 2 else
                                                   (g.k_pos * xy, g.a_pos * xy, g.eps_pos * xy, g.q_pos * xy)),
                           g.phi_pos, g.chi_max_pos)
               for i in range(3)]
        u1, phi_d, theta_d = thrust_and_tilt(acc[0], acc[1], acc[2], m, grav, g.tilt_max, g.u1_min_g * m * grav)
        u2, u3, u4 = attitude_torques(
            n, (phi_d, theta_d), est, ref,
            lambda i, ea, dea: self._law(3 + i, ea, dea, dt_s, g.k_att, g.a_att, g.eps_att, g.q_att,
                                         g.phi_att, g.chi_max_att, g.rate_max if i < 2 else 0.0))
        return Wrench(u1, u2, u3, u4)

    def adapt(self) -> None:
        """Nothing to defer: this controller's integrators step inside update()."""

    def diagnostics(self) -> dict[str, float]:
        names = ("f", "r", "d", "phi", "theta", "psi")
        out = {f"s_{a}": s for a, s in zip(names, self._s)}
        out.update({f"chi_{a}": c for a, c in zip(names, self._chi)})
        return out
