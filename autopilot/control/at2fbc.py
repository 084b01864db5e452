"""AT2FBC: adaptive interval type-2 fuzzy backstepping control (paper Sec. 4, Eqs. 23-33).

Owns: the paper's controller with the errata of DESIGN 4 and the constants the
paper leaves out (chosen below, exposed as parameters AT_*).

Surfaces (Eqs. 23-26), errors actual - desired, phi* = theta* = 0 (Eq. 27),
position errors in the HEADING frame (forward f, right r; DESIGN 4 erratum 3):
  s_z = e_z' + c_z e_z,                      s_psi = e_psi' + c_psi e_psi,
  s_theta = c1t e_f' + c2t e_f + theta' + c3t theta,
  s_phi   = c1p e_r' + c2p e_r + phi'   + c3p phi.
Near hover e_f'' ~ b theta with b = -g and e_r'' ~ b phi with b = +g (NED). On
s = 0 the position error obeys e''' + c3 e'' + b c1 e' + b c2 e = 0, Hurwitz iff
c3 > 0, b c1 > 0, b c2 > 0 and c3 |c1| > |c2| (DESIGN 4 erratum 2): so c1t, c2t
< 0 and c1p, c2p > 0. The paper's s_phi with all c > 0 has one unstable root.
Defaults: |c1| = 12/g, |c2| = 8/g (the surface numbers of the GFDTSMC of the
paper's Table 2) with c3 = 7.5: roots -5.6 and -0.94 +- 0.73j (c3 = 6 would be
a triple pole at -2; the faster attitude part is what keeps the faulted vehicle
on the path on real sensors, configs/controllers/at2fbc.yaml says how measured),
and c_z = c_psi = 2 rad/s, matching the reaching rate k_j1 = 2 of Table 1.

Tilt and rate bounds (the paper has none): c1 e' + c2 e is the implicit attitude
setpoint -c3 theta*; it is clipped to +-c3 tilt_max. The surface is then used as
s_theta = theta' - r_theta with the implicit rate setpoint
r_theta = -(c3 theta + c1 e' + c2 e) clipped to +-rate_max, or to the per-direction
bounds of set_rate_bounds (active FTC) (identical to Eq. 23 while nothing clips). While a part is clipped its derivative is left out of the
known terms. U1 is kept in [u1_min_g, u1_max_g] m g and the cos(phi) cos(theta)
divisor of Eq. (28) is floored at cos(1.5 tilt_max) so U1 stays positive.

Default gains (configs/controllers/at2fbc.yaml) keep Table 1 except k11 = 4,
k21, k31 = 100, k41 = 10 and gentle tilt/rate bounds: with Task 1's faults the
vehicle keeps only ~0.02 N m of right-roll and nose-down torque, and k = 2 (a
2 rad/s rate loop) lets rates build up that this cannot stop (measured: the
flight drifts away; at2fbc_table1.yaml has Table 1 exactly for comparison).

Laws (28)-(31) with fuzzy terms y_i = theta_i . alpha_i (Eq. 18) and the
adaptive laws (32)-(33) with sigma-modification, integrated by forward Euler:
  theta_i' = gamma_theta (s_i alpha_i - sigma_i sigma_theta theta_i),
  k_i2'    = gamma_k (s_i tanh(s_i/eps) - sigma_k k_i2).
gamma_k = 10 (the paper gives none) makes the leak sigma_k gamma_k = 1 /s, the
same as sigma_theta gamma_theta of Table 1.

Leakage (leakage, AT_LEAK): 0 = sigma-modification as Eq. (32) writes it,
sigma_i = 1. Its equilibrium theta = s alpha / sigma holds a constant
disturbance d only with a standing error s = d / (k_i1 + |alpha|^2 / sigma_theta)
(the yaw offset after the coaxial fault, ~0.06 rad). 1 = switching-sigma
(Ioannou & Tsakalis, IEEE TAC 31(11), 1986; Ioannou & Sun, Robust Adaptive
Control, 1996, ch. 8): sigma_i = 0 while ||theta_i|| <= M0_i, rising linearly to
1 at 2 M0_i, per channel (AT_M0_Z, AT_M0_ATT for phi and theta, AT_M0_PSI);
M0_i = 0 is sigma-modification. The same Lyapunov argument as Eqs. (45)-(47)
bounds theta_i, since the leak term sigma_i theta~^T theta is >= 0 outside the
ball once M0_i >= ||theta_i*||. The k_i2 law keeps sigma-modification: its
driving term s tanh(s/eps) >= 0 would otherwise grow k_i2 on noise alone.

model_terms (AT_MODEL): 0 = the paper's form, the fuzzy systems approximate ALL
of h_i (Eqs. 34, 51) including terms measured exactly; 1 = the measured and
nominal parts of h_i (c e' terms, reference accelerations, the U1 coupling of
x'' and y'' through the nominal model, drag and the Euler-rate coupling of
Eq. 17) go in the law explicitly and the fuzzy systems approximate only the
unknown remainder (faults, model error). Both are reported by bench/task1_inprocess.py.

Fuzzy inputs (fuzzy_inputs, AT_FZ_INPUT): 0 = the paper's (z, z'), (phi, phi'),
(theta, theta'), (psi, psi') (Sec. 5); 1 = the channel's tracking error and its
rate. Each divided by its scale (AT_SC_*) and clipped to [-1, 1].

Inputs carry no fault or plant information (StateEstimate, Reference only).
Frames NED/FRD, heading frame for x, y. Units SI.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from autopilot.control.common import Nominal, gain
from autopilot.control.fuzzy import IT2FuzzyBank
from autopilot.topics import Wrench

_PI = math.pi
_TWO_PI = 2.0 * math.pi

_SAT_THRUST_N = 0.01        # unallocated beyond these counts as saturated (set_saturation)
_SAT_TORQUE_NM = 1e-4


def _opt(default, param: str, lo: float, hi: float, unit: str, doc: str):
    """A gain with a default (an option the paper's form does not have), also a MAVLink parameter."""
    return field(default=default, metadata=gain(param, lo, hi, unit, doc).metadata)


@dataclass(frozen=True)
class AT2FBCGains:
    """Every constant of the AT2FBC (Table 1 and our choices); one MAVLink parameter each."""

    k1_z: float = gain("AT_K1_Z", 0.0, 200.0, "1/s", "k11 reaching gain of s_z (Table 1: 2)")
    k1_phi: float = gain("AT_K1_PHI", 0.0, 200.0, "1/s", "k21 reaching gain of s_phi (Table 1: 2)")
    k1_theta: float = gain("AT_K1_THE", 0.0, 200.0, "1/s", "k31 reaching gain of s_theta (Table 1: 2)")
    k1_psi: float = gain("AT_K1_PSI", 0.0, 200.0, "1/s", "k41 reaching gain of s_psi (Table 1: 2)")
    k2_init: float = gain("AT_K2_INIT", 0.0, 20.0, "1/s^2", "initial adaptive robust gain k_i2(0) (Table 1: 1)")
    sigma_theta: float = gain("AT_SIG_TH", 0.0, 1.0, "", "sigma-modification of theta_i (Table 1: 1e-2)")
    gamma_theta: float = gain("AT_GAM_TH", 0.0, 1000.0, "", "adaptation rate of theta_i (Table 1: 100)")
    sigma_k: float = gain("AT_SIG_K", 0.0, 10.0, "", "sigma-modification of k_i2 (Table 1: 1e-1)")
    gamma_k: float = gain("AT_GAM_K", 0.0, 1000.0, "", "adaptation rate of k_i2 (ours: 10, leak 1 /s)")
    eps: float = gain("AT_EPS", 1e-6, 1.0, "1/s", "tanh boundary layer eps_v (Table 1: 1e-3)")
    c_z: float = gain("AT_CZ", 0.01, 20.0, "1/s", "c_z of s_z (Eq. 25)")
    c_psi: float = gain("AT_CPSI", 0.01, 20.0, "1/s", "c_psi of s_psi (Eq. 26)")
    c1_theta: float = gain("AT_C1_THE", -5.0, 0.0, "rad s/m", "c1t on e_f' (NED: < 0)")
    c2_theta: float = gain("AT_C2_THE", -5.0, 0.0, "rad/m", "c2t on e_f (NED: < 0)")
    c3_theta: float = gain("AT_C3_THE", 0.01, 50.0, "1/s", "c3t on theta (> 0)")
    c1_phi: float = gain("AT_C1_PHI", 0.0, 5.0, "rad s/m", "c1p on e_r' (NED: > 0)")
    c2_phi: float = gain("AT_C2_PHI", 0.0, 5.0, "rad/m", "c2p on e_r (NED: > 0)")
    c3_phi: float = gain("AT_C3_PHI", 0.01, 50.0, "1/s", "c3p on phi (> 0)")
    tilt_max: float = gain("AT_TILT_MAX", 0.05, 1.2, "rad", "bound of the implicit roll/pitch setpoint")
    rate_max: float = gain("AT_RATE_MAX", 0.05, 10.0, "rad/s", "bound of the implicit roll/pitch rate setpoint")
    u1_min_g: float = gain("AT_U1_MIN_G", 0.0, 1.0, "", "U1 floor as a fraction of nominal m g")
    u1_max_g: float = gain("AT_U1_MAX_G", 1.0, 4.0, "", "U1 ceiling as a fraction of nominal m g")
    model_terms: int = gain("AT_MODEL", 0, 1, "", "0 paper form (fuzzy learns all h_i), 1 explicit known terms")
    fuzzy_inputs: int = gain("AT_FZ_INPUT", 0, 1, "", "fuzzy inputs: 0 states (Sec. 5), 1 tracking errors")
    mf_sigma: float = gain("AT_MF_SIGMA", 0.1, 2.0, "", "std of the Gaussian MFs on [-1, 1] (Eq. 9)")
    lmf_ratio: float = gain("AT_LMF_RATIO", 0.05, 1.0, "", "lower MF / upper MF (Eq. 9: 0.8)")
    sc_z: float = gain("AT_SC_Z", 0.01, 100.0, "m", "fuzzy input scale of z (or e_z)")
    sc_dz: float = gain("AT_SC_DZ", 0.01, 100.0, "m/s", "fuzzy input scale of z' (or e_z')")
    sc_att: float = gain("AT_SC_ATT", 0.01, 3.2, "rad", "fuzzy input scale of phi and theta")
    sc_datt: float = gain("AT_SC_DATT", 0.01, 50.0, "rad/s", "fuzzy input scale of phi' and theta'")
    sc_psi: float = gain("AT_SC_PSI", 0.01, 3.2, "rad", "fuzzy input scale of psi (or e_psi)")
    sc_dpsi: float = gain("AT_SC_DPSI", 0.01, 50.0, "rad/s", "fuzzy input scale of psi' (or e_psi')")
    # Options beyond the paper's form; the defaults ARE the paper's form, so a gains
    # file without these keys (at2fbc_table1.yaml) flies Eqs. (32)-(33) as written.
    leakage: int = _opt(0, "AT_LEAK", 0, 1, "", "theta leakage: 0 sigma-modification (Eq. 32), "
                        "1 switching-sigma (none while ||theta_i|| <= AT_M0_*)")
    m0_z: float = _opt(0.0, "AT_M0_Z", 0.0, 1e4, "m/s^2", "switching-sigma ball of theta_1 (0 = always leak)")
    m0_att: float = _opt(0.0, "AT_M0_ATT", 0.0, 1e4, "rad/s^2", "the same for theta_2, theta_3 (phi, theta)")
    m0_psi: float = _opt(0.0, "AT_M0_PSI", 0.0, 1e4, "rad/s^2", "the same for theta_4 (psi)")

    def __post_init__(self):
        for ch, c1, c2, c3 in (("theta", self.c1_theta, self.c2_theta, self.c3_theta),
                               ("phi", self.c1_phi, self.c2_phi, self.c3_phi)):
            if not c3 * abs(c1) > abs(c2) > 0.0:
                raise ValueError(f"AT2FBC s_{ch}: need c3 |c1| > |c2| > 0 for a Hurwitz surface "
                                 f"(c1={c1:g}, c2={c2:g}, c3={c3:g})")
        if self.u1_min_g >= self.u1_max_g:
            raise ValueError("AT2FBC: u1_min_g must be below u1_max_g")


class AT2FBC:
    """The paper's controller; see the module docstring for the equations."""

    name = "at2fbc"
    tilt_setpoint = False       # phi* = theta* = 0 by design (Eq. 27)

    def __init__(self, nominal: Nominal, gains: AT2FBCGains):
        self.nominal = nominal
        self._theta = np.zeros((4, 25))
        self._col = np.zeros((4, 1))
        self._leak = np.zeros((4, 1))
        self._pending = None
        self._frozen = (False, False, False, False)
        self.set_gains(gains)
        self.reset()

    def set_saturation(self, unallocated) -> None:
        """The wrench the allocator could not give this step (PX4's setSaturationStatus). The
        adaptive laws of each channel that lost some (z: thrust, phi/theta/psi: torques) do not
        learn from this step (theta_i and k_i2 hold; the leak still acts), so adaptation does not
        wind up against a force the rotors cannot make. Called after update(), before adapt()."""
        u = unallocated
        self._frozen = (abs(u.thrust_n) > _SAT_THRUST_N, abs(u.roll_nm) > _SAT_TORQUE_NM,
                        abs(u.pitch_nm) > _SAT_TORQUE_NM, abs(u.yaw_nm) > _SAT_TORQUE_NM)

    def set_gains(self, gains: AT2FBCGains) -> None:
        """Live retune; keeps theta_i and k_i2 (the fuzzy grid is rebuilt from the new scales)."""
        self.adapt()                # the last step learns with the gains it was computed with
        self.gains = g = gains
        n = self.nominal
        sc = ((g.sc_z, g.sc_dz), (g.sc_att, g.sc_datt), (g.sc_att, g.sc_datt), (g.sc_psi, g.sc_dpsi))
        bank = IT2FuzzyBank(np.array(sc), n_mf=5, sigma=g.mf_sigma, lower_ratio=g.lmf_ratio)
        # theta_i live in the bank's own array (no copy per step), carried over here.
        bank.theta[...] = self._theta
        self._bank, self._theta, self._inv_scales = bank, bank.theta, bank.inv_scales
        m, (ix, iy, iz) = n.mass_kg, n.inertia_kg_m2
        self._mg = m * n.gravity_m_s2
        self._cos_floor = math.cos(min(1.2, 1.5 * g.tilt_max))
        self._drag = tuple(k / m for k in n.linear_drag_n_s_m)
        kp, kq, kr = n.angular_drag_n_m_s_rad
        self._rot = ((iy - iz) / ix, (iz - ix) / iy, (ix - iy) / iz, kp / ix, kq / iy, kr / iz)
        self.set_rate_bounds(None)
        self._decay_theta = g.gamma_theta * g.sigma_theta
        self._gamma_theta = g.gamma_theta
        self._switching = g.leakage == 1
        # 1 / M0 per channel; M0 = 0 (infinite ratio) is the full leak, i.e. Eq. (32).
        self._inv_m0 = tuple(1.0 / m if m > 0.0 else math.inf for m in (g.m0_z, g.m0_att, g.m0_att, g.m0_psi))
        self._decay_k = g.gamma_k * g.sigma_k
        self._gamma_k = g.gamma_k
        self._m, self._g, self._inertia = m, n.gravity_m_s2, (ix, iy, iz)
        # Gains unpacked once per retune: update() runs at 250 Hz.
        self._k = (g.c_z, g.c_psi, g.c1_theta, g.c2_theta, g.c3_theta, g.c1_phi, g.c2_phi, g.c3_phi,
                   g.c3_theta * g.tilt_max, g.c3_phi * g.tilt_max, g.eps,
                   g.k1_z, g.k1_phi, g.k1_theta, g.k1_psi, g.model_terms == 1, g.fuzzy_inputs == 0,
                   g.u1_min_g * self._mg, g.u1_max_g * self._mg)

    def set_rate_bounds(self, bounds) -> None:
        """(theta_lo, theta_hi, phi_lo, phi_hi) rad/s for the implicit rate setpoints (active FTC: the
        fault manager's direction-dependent bounds), or None: +-rate_max."""
        r = self.gains.rate_max
        self._rate_bounds = (-r, r, -r, r) if bounds is None else tuple(bounds)

    def reset(self) -> None:
        self._pending = None
        self._theta[:] = 0.0
        k = self.gains.k2_init
        self._k2 = (k, k, k, k)
        self._s = (0.0, 0.0, 0.0, 0.0)
        self._y = (0.0, 0.0, 0.0, 0.0)

    def update(self, t_s, dt_s, est, ref) -> Wrench:
        # Plain floats, locals and one fused fuzzy call: this runs at 250 Hz and every
        # numpy call or attribute lookup saved is ~0.1-0.5 us (bench/autopilot_step.py).
        if self._pending is not None:
            self.adapt()
        (cz, cpsi, c1t, c2t, c3t, c1p, c2p, c3p, lim_t, lim_p, eps, k1z, k1p, k1t, k1s,
         explicit, state_inputs, u1_lo, u1_hi) = self._k
        m, grav = self._m, self._g
        ix, iy, iz = self._inertia
        phi, theta, psi = est.euler_rad
        dphi, dtheta, dpsi = est.euler_rate_rad_s
        # tracking_errors() and velocity_heading() inlined: heading-frame errors (rotation by -psi).
        c, s = math.cos(psi), math.sin(psi)
        px, py, pz = est.p_W_m
        rx, ry, rz = ref.p_W_m
        mvx, mvy, mvz = est.v_W_m_s
        wx, wy, wz = ref.v_W_m_s
        ax, ay, az = ref.a_W_m_s2
        ex, ey = px - rx, py - ry
        dx, dy = mvx - wx, mvy - wy
        ef, er, ez = c * ex + s * ey, -s * ex + c * ey, pz - rz
        vf, vr, vz = c * dx + s * dy, -s * dx + c * dy, mvz - wz
        epsi = (psi - ref.yaw_rad + _PI) % _TWO_PI - _PI          # wrap_pi
        dpsi_e = dpsi - ref.yaw_rate_rad_s
        s_z = vz + cz * ez
        s_psi = dpsi_e + cpsi * epsi
        # The position parts are the implicit tilt setpoints (-c3 theta*), bounded,
        # and so is the implied attitude rate setpoint -(c3 theta + c1 e' + c2 e).
        pt = c1t * vf + c2t * ef
        free_t = -lim_t < pt < lim_t
        if not free_t:
            pt = lim_t if pt > 0.0 else -lim_t
        rt = -(pt + c3t * theta)
        lo_t, hi_t, lo_p, hi_p = self._rate_bounds
        rate_t = lo_t < rt < hi_t
        if not rate_t:
            rt = hi_t if rt > 0.0 else lo_t
        pp = c1p * vr + c2p * er
        free_p = -lim_p < pp < lim_p
        if not free_p:
            pp = lim_p if pp > 0.0 else -lim_p
        rp = -(pp + c3p * phi)
        rate_p = lo_p < rp < hi_p
        if not rate_p:
            rp = hi_p if rp > 0.0 else lo_p
        s_theta = dtheta - rt
        s_phi = dphi - rp

        # Fuzzy inputs over their scales, clipped to [-1, 1] (as np.clip: NaN stays NaN).
        i0, i1, i2, i3, i4, i5, i6, i7 = self._inv_scales
        if state_inputs:
            u0, u1_, u6, u7 = pz * i0, mvz * i1, psi * i6, dpsi * i7
        else:
            u0, u1_, u6, u7 = ez * i0, vz * i1, epsi * i6, dpsi_e * i7
        u2, u3, u4, u5 = phi * i2, dphi * i3, theta * i4, dtheta * i5
        u0 = -1.0 if u0 < -1.0 else 1.0 if u0 > 1.0 else u0
        u1_ = -1.0 if u1_ < -1.0 else 1.0 if u1_ > 1.0 else u1_
        u2 = -1.0 if u2 < -1.0 else 1.0 if u2 > 1.0 else u2
        u3 = -1.0 if u3 < -1.0 else 1.0 if u3 > 1.0 else u3
        u4 = -1.0 if u4 < -1.0 else 1.0 if u4 > 1.0 else u4
        u5 = -1.0 if u5 < -1.0 else 1.0 if u5 > 1.0 else u5
        u6 = -1.0 if u6 < -1.0 else 1.0 if u6 > 1.0 else u6
        u7 = -1.0 if u7 < -1.0 else 1.0 if u7 > 1.0 else u7
        th = self._theta
        (l1, l2, l3, l4, r1, r2, r3, r4), alpha2 = self._bank.evaluate_normalised(
            (u0, u1_, u2, u3, u4, u5, u6, u7), th)
        y1, y2, y3, y4 = 0.5 * (l1 - r1), 0.5 * (l2 - r2), 0.5 * (l3 - r3), 0.5 * (l4 - r4)
        k2z, k2p, k2t, k2s = self._k2
        tanh = math.tanh
        tz, tp, tt, ts = tanh(s_z / eps), tanh(s_phi / eps), tanh(s_theta / eps), tanh(s_psi / eps)
        cphi = math.cos(phi)
        cc = cphi * math.cos(theta)
        if cc < self._cos_floor:
            cc = self._cos_floor
        drag_f, drag_r, drag_d = self._drag
        h1 = cz * vz - az - drag_d * mvz if explicit else 0.0
        u1 = m / cc * (y1 + h1 + grav + k1z * s_z + k2z * tz)
        u1 = u1_lo if u1 < u1_lo else u1_hi if u1 > u1_hi else u1
        if explicit:
            cxy, cyz, czx, dp, dq, dr = self._rot
            h2 = cxy * dtheta * dpsi - dp * dphi
            h3 = cyz * dphi * dpsi - dq * dtheta
            h4 = cpsi * dpsi_e - ref.yaw_acc_rad_s2 + czx * dphi * dtheta - dr * dpsi
            # d/dt of the unclipped parts of the rate setpoints (zero while clipped);
            # heading-frame accelerations from the nominal model with this U1.
            if rate_p:
                h2 += c3p * dphi
                if free_p:
                    a_r = u1 / m * math.sin(phi) - drag_r * (-s * mvx + c * mvy)
                    h2 += c1p * (a_r - (-s * ax + c * ay)) + c2p * vr
            if rate_t:
                h3 += c3t * dtheta
                if free_t:
                    a_f = -u1 / m * cphi * math.sin(theta) - drag_f * (c * mvx + s * mvy)
                    h3 += c1t * (a_f - (c * ax + s * ay)) + c2t * vf
        else:
            h2 = h3 = h4 = 0.0
        u2 = ix * (-y2 - h2 - k1p * s_phi - k2p * tp)
        u3 = iy * (-y3 - h3 - k1t * s_theta - k2t * tt)
        u4 = iz * (-y4 - h4 - k1s * s_psi - k2s * ts)

        # The adaptive laws (32)-(33) of this step change only the NEXT step's output:
        # adapt() applies them, called by the vehicle once the actuator answer is out.
        self._pending = (dt_s, s_z, s_phi, s_theta, s_psi, tz, tp, tt, ts, alpha2)
        self._s = (s_z, s_phi, s_theta, s_psi)
        self._y = (y1, y2, y3, y4)
        return Wrench(u1, u2, u3, u4)

    def adapt(self) -> None:
        """The last update()'s step of the adaptive laws (32)-(33), forward Euler over its
        control period. update() runs it first if nobody did, so calling it is optional;
        the vehicle calls it after answering the sim, which takes it off the lockstep's
        critical path (the same numbers either way)."""
        pending = self._pending
        if pending is None:
            return
        self._pending = None
        dt_s, s_z, s_phi, s_theta, s_psi, tz, tp, tt, ts, alpha2 = pending
        th = self._theta
        # The bank gives 2 alpha; halving the gain instead is exact (powers of 2 scale exactly).
        col = self._col
        hg = 0.5 * (dt_s * self._gamma_theta)
        col[0, 0], col[1, 0], col[2, 0], col[3, 0] = hg * s_z, hg * s_phi, hg * s_theta, hg * s_psi
        frozen = self._frozen
        if frozen != (False, False, False, False):
            self._frozen = (False, False, False, False)
            for i in range(4):
                if frozen[i]:
                    col[i, 0] = 0.0
            tz, tp, tt, ts = (0.0 if f else t for f, t in zip(frozen, (tz, tp, tt, ts)))
        if self._switching:
            self._switching_leak(th, dt_s)
        else:
            th *= 1.0 - dt_s * self._decay_theta
        alpha2 *= col
        th += alpha2
        dk = 1.0 - dt_s * self._decay_k
        gk = dt_s * self._gamma_k
        k2z, k2p, k2t, k2s = self._k2
        self._k2 = (k2z * dk + gk * s_z * tz, k2p * dk + gk * s_phi * tp,
                    k2t * dk + gk * s_theta * tt, k2s * dk + gk * s_psi * ts)

    def _switching_leak(self, th, dt_s: float) -> None:
        """Eq. (32)'s leak -sigma gamma theta_i as switching-sigma (Ioannou & Tsakalis 1986):
        none while ||theta_i|| <= M0_i, ramping linearly to the full sigma at 2 M0_i.
        Inside the ball theta_i integrates s_i alpha_i freely, so a constant disturbance
        is learned with no standing error; outside it the leak bounds theta_i as
        sigma-modification does. M0_i = 0 is sigma-modification itself."""
        full = dt_s * self._decay_theta
        leak = self._leak
        for i, sq in enumerate((th * th).sum(axis=1).tolist()):
            r = math.sqrt(sq) * self._inv_m0[i] - 1.0 if sq > 0.0 else -1.0
            leak[i, 0] = 1.0 if r <= 0.0 else 1.0 - full * (r if r < 1.0 else 1.0)
        th *= leak

    def diagnostics(self) -> dict[str, float]:
        self.adapt()                # report the state after the last step, learning included
        norms = np.sqrt((self._theta * self._theta).sum(axis=1)).tolist()
        out = {}
        for i, ch in enumerate(("z", "phi", "theta", "psi")):
            out[f"s_{ch}"] = self._s[i]
            out[f"theta_norm_{ch}"] = norms[i]
            out[f"k2_{ch}"] = self._k2[i]
            out[f"fuzzy_{ch}"] = self._y[i]
        return out
