"""Rotor effectiveness k_i = 1 - beta_i, estimated online from the IMU and the vehicle's own commands.

Owns: a Kalman filter on k_1..k_6 (with a common thrust scale c) and its
per-rotor uncertainty. Inputs are ONLY what the vehicle has: the raw IMU
(gyro omega_B, accelerometer specific force f_B), the rotor speed commands it
sent, the NOMINAL airframe (configs/autopilot/nominal_airframe.yaml) and its
nominal motor lag. It never sees the plant's beta, a fault schedule or the
sim's parameters (tests/test_boundaries.py).

Model (nominal airframe, FRD, one control period h, command c_i held over it):
- motor lag: W(t) = c + (W0 - c) e^{-t/tau}, exactly; the period's mean of W^2
  is c^2 + 2 c D m1 + D^2 m2 with m1 = tau/h (1 - a), m2 = tau/(2h) (1 - a^2);
- rotational: I omega' = U(k) - omega x (I omega) - omega x h_rot - k_ang omega,
  h_rot = JH sum_i s_i W_i (s_i = -YAW_SIGN_i), U rows as Eq. (3) with k_i on
  each rotor: roll only from rotors 1, 3, pitch only from 2, 4;
- translational, along z_B: -m f_z = c sum_i Kt_i k_i W_i^2 (c = nominal over
  true mass: one factor for every rotor). The rotational rows carry the same factor
  (nominal over true inertia, on the rotors' and the other torques alike): a payload changes mass and inertia together, and a
  separate inertia factor would be indistinguishable from a loss common to rotors
  1 and 3 (or 2 and 4) in level flight.
Incremental form: over a window of M periods the measured angular
acceleration is (omega_end - omega_start) / (M h) - the gyro's bias cancels and
its noise does not pile up (a telescoping sum) - and each row compares it with
what the commanded W^2 of the same window should have produced. What no rotor
explains goes elsewhere: a change common to every rotor's thrust is the mass
factor c (Task 3's +20 % mass and inertia are c = 1/1.2, not a rotor fault).

Three small filters, since the rows separate: roll (k1, k3), pitch (k2, k4)
and yaw + thrust (k5, k6, c); the peripherals' small yaw and thrust enter the
third with their current estimates. How each rotor is told apart from its
partner: a rotor only ever pushes one way (W^2 >= 0) and k <= 1, so a
shortfall of roll torque to the right can only be rotor 1, to the left rotor 3
(likewise 4/2 in pitch). The coaxial pair has the same thrust and opposite
reaction torques: a loss of rotor 5 is a thrust shortfall WITH a yaw torque of
one sign, rotor 6 of the other sign, a mass change a thrust shortfall with no
yaw torque. An abrupt thrust shortfall goes to the mass factor only when the
yaw innovation of its windows is nearer none than the torque a coaxial rotor's
loss of that thrust would cause (K'd/K't of it): a small coaxial loss (beta 0.2)
shows its thrust far beyond ``jump_sigma`` while its yaw torque stays below it.
A loss common to both coaxial rotors is indistinguishable from a
mass change (and is flown the same way). Clipping k to [0, k_ceiling] after
every update is what makes these sign arguments act in the filter; the
ceiling sits a little above 1 (reported k is at most 1) because a clip AT 1
ratchets noisy estimates down (measured: every k 0.94 after 15 s of noisy hover).

Excitation gating: the filters update only airborne (the caller says so; ground
contact holds omega at zero) and with the window's thrust above a floor; the
random walk on k grows each variance only up to ``var_max``, so a direction the
motion does not excite (e.g. k1 + k3 in level flight, where W1 ~ W3) keeps a
bounded, honest uncertainty instead of drifting. An innovation beyond
``jump_sigma`` standard deviations (an abrupt fault) inflates the variance of
the rotors that row sees, so a loss is followed within a few windows, while the
small steady random walk keeps the healthy estimate quiet. Two directions no window
determines are fixed: every row sees only c k_i, so after each update the strongest
rotor is put at k = 1 and the common factor goes to c (``_pin_gauge``); and a roll or
pitch pair's sum (k1 + k3 in level flight) gets a slower walk than its ratio (the
walks are anticorrelated by ``q_pair_anti``), so a transient does not move both.

Arithmetic: Python floats, fixed order (no BLAS, no numpy): the same inputs
give the same estimate on any machine. Units SI.
Must not: import pymavlink, sockets, clocks or files, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from mqshared.airframe import N_ROTORS, ROTOR_XY_UNIT, YAW_SIGN, Airframe


@dataclass(frozen=True)
class EffectivenessConfig:
    """The estimator's tuning (documented defaults; see the module docstring)."""

    window_periods: int = 3              # control periods per update (12 ms at 250 Hz)
    gyro_noise_rad_s: float = 0.003      # 1-sigma per sample, as configs/autopilot/estimator.yaml assumes
    accel_noise_m_s2: float = 0.05
    torque_floor_nm: float = 0.002       # unmodelled torque per window (1-sigma)
    thrust_floor_n: float = 0.05         # unmodelled thrust per window
    q_k: float = 4e-6                    # random-walk variance of k per window (0.002^2)
    q_c: float = 1e-8                    # ... of the mass factor (it moves on jumps, see below)
    q_pair_anti: float = 0.8             # roll/pitch pair: the walk's anticorrelation (sum mode slower)
    var_max: float = 0.09                # 0.3^2: a variance no excitation has bounded stops growing here
    jump_sigma: float = 4.0              # innovation beyond this many sigma: an abrupt change
    jump_var: float = 0.04               # added to the variances of the rotors that row sees
    k_ceiling: float = 1.1               # the filters' upper clip on k (reported k: at most 1)
    thrust_gate: float = 0.5             # update only with the window's thrust above this share of m g


class _Filter:
    """A Kalman filter with identity dynamics on a few states, scalar measurements in turn."""

    def __init__(self, x0, var0, lo, hi):
        self.n = len(x0)
        self.z_prev = {}                  # row -> its last normalised innovation
        self.x = list(x0)
        self.P = [[var0[i] if i == j else 0.0 for j in range(self.n)] for i in range(self.n)]
        self.lo, self.hi = lo, hi

    def predict(self, q, var_max: float, anti: float = 0.0) -> None:
        """Random walk q_i per state; ``anti`` (2 states) anticorrelates the pair's walks."""
        P = self.P
        grow = [P[i][i] < var_max for i in range(self.n)]
        for i in range(self.n):
            if grow[i]:
                P[i][i] += q[i]
        if anti and grow[0] and grow[1]:
            d = anti * math.sqrt(q[0] * q[1])
            P[0][1] -= d
            P[1][0] -= d

    def update(self, row: str, h, residual: float, r: float, jump_sigma: float, jump_var: float, jumpable,
               both_ways=()) -> float:
        """One measurement y = h . x + noise(r), residual = y - h . x (h linearised at x).
        An abrupt change is a jump of this row beyond ``jump_sigma`` after one of the same sign
        beyond half of it (one window of noise alone is no fault). Returns the normalised innovation."""
        n, P = self.n, self.P
        ph = [sum(P[i][j] * h[j] for j in range(n)) for i in range(n)]
        s = sum(h[i] * ph[i] for i in range(n)) + r
        z = residual / math.sqrt(s)
        z_prev = self.z_prev.get(row, 0.0)
        self.z_prev[row] = z
        if abs(z) > jump_sigma and z * z_prev > 0.0 and abs(z_prev) > 0.5 * jump_sigma:
            # Only the states that this residual would LOWER: k <= 1 and W^2 >= 0, so a
            # shortfall in one direction is a loss of the rotors that push that way.
            for i in jumpable:
                if h[i] * residual < 0.0 or i in both_ways:
                    P[i][i] += jump_var
            ph = [sum(P[i][j] * h[j] for j in range(n)) for i in range(n)]
            s = sum(h[i] * ph[i] for i in range(n)) + r
        inv = 1.0 / s
        x = self.x
        for i in range(n):
            x[i] += ph[i] * inv * residual
            x[i] = self.lo[i] if x[i] < self.lo[i] else self.hi[i] if x[i] > self.hi[i] else x[i]
        for i in range(n):
            for j in range(n):
                P[i][j] -= ph[i] * ph[j] * inv
        return z


@dataclass(frozen=True, slots=True)
class EffectivenessEstimate:
    """k_i in [0, 1] per rotor 1..6 (index 0..5), its 1-sigma, and the mass factor."""

    time_usec: int
    k: tuple[float, ...]
    sigma: tuple[float, ...]
    mass_factor: float               # nominal / true mass, as the thrust row sees it
    updated: bool                    # a filter update happened at this step
    surprise: float = 0.0            # the update's largest |normalised innovation| of a rotor row


class EffectivenessEstimator:
    """Feed ``step`` once per control period, then ``command`` with what was sent."""

    def __init__(self, airframe: Airframe, period_s: float, config: EffectivenessConfig | None = None):
        self.config = cfg = config or EffectivenessConfig()
        if cfg.window_periods < 1 or not period_s > 0.0:
            raise ValueError("effectiveness: need window_periods >= 1 and period_s > 0")
        r = airframe.rotors
        self._h = float(period_s)
        tau = r.time_constant_s
        a = math.exp(-self._h / tau) if tau > 0.0 else 0.0
        self._a = a
        self._m1 = tau / self._h * (1.0 - a) if tau > 0.0 else 0.0
        self._m2 = tau / (2.0 * self._h) * (1.0 - a * a) if tau > 0.0 else 0.0
        self._kt = tuple(r.thrust_coeff_n_s2)
        self._kd = tuple(r.drag_torque_coeff_n_m_s2)
        l_m = airframe.arm_length_m
        self._roll = tuple(-ROTOR_XY_UNIT[i][1] * l_m * self._kt[i] for i in range(N_ROTORS))
        self._pitch = tuple(ROTOR_XY_UNIT[i][0] * l_m * self._kt[i] for i in range(N_ROTORS))
        self._yaw = tuple(YAW_SIGN[i] * self._kd[i] for i in range(N_ROTORS))
        self._spin = tuple(-airframe.rotor_inertia_kg_m2 * s for s in YAW_SIGN)
        self._inertia = tuple(airframe.inertia_kg_m2)
        self._ang_drag = tuple(airframe.angular_drag_n_m_s_rad)
        self._mass = airframe.mass_kg
        self._weight = airframe.mass_kg * airframe.gravity_m_s2
        m = cfg.window_periods
        ix, iy, iz = self._inertia
        g = math.sqrt(2.0) * cfg.gyro_noise_rad_s / (m * self._h)
        self._r_roll = (ix * g) ** 2 + cfg.torque_floor_nm ** 2
        self._r_pitch = (iy * g) ** 2 + cfg.torque_floor_nm ** 2
        self._r_yaw = (iz * g) ** 2 + cfg.torque_floor_nm ** 2
        self._r_thrust = (self._mass * cfg.accel_noise_m_s2) ** 2 / m + cfg.thrust_floor_n ** 2
        self.reset()

    def reset(self) -> None:
        cfg = self.config
        v0 = cfg.var_max
        hi = cfg.k_ceiling
        self._f13 = _Filter([1.0, 1.0], [v0, v0], [0.0, 0.0], [hi, hi])
        self._f24 = _Filter([1.0, 1.0], [v0, v0], [0.0, 0.0], [hi, hi])
        self._fc = _Filter([1.0, 1.0, 1.0], [v0, v0, 0.01], [0.0, 0.0, 0.5], [hi, hi, 1.5])
        self._w = None                   # modelled rotor speeds now
        self._cmd = None                 # the command held over the current period
        self._omega_prev = None
        self._mass_jump_pending = False
        self._surprise = 0.0
        self._open_window()
        self._last = None

    def _open_window(self) -> None:
        self._n = 0
        self._omega0 = None
        self._xbar = [0.0] * N_ROTORS     # sum over the window of each period's mean W^2
        self._xnow = [0.0] * N_ROTORS     # sum of W^2 at the IMU samples
        self._known = [0.0, 0.0, 0.0]     # sum of the modelled non-rotor torques
        self._fz = 0.0

    # -- per control period ---------------------------------------------------
    def step(self, time_usec: int, gyro_B_rad_s, accel_B_m_s2, airborne: bool) -> EffectivenessEstimate:
        """The IMU sample at the end of the period the last command was held over."""
        updated = False
        self._surprise = 0.0
        if self._cmd is not None and self._w is not None:
            xbar, w_end = self._advance_motors()
            if airborne:
                updated = self._accumulate(gyro_B_rad_s, accel_B_m_s2, xbar, w_end)
            else:
                self._open_window()
        self._omega_prev = tuple(gyro_B_rad_s)
        self._last = self._estimate(time_usec, updated)
        return self._last

    def command(self, w_cmd_rad_s) -> None:
        """The rotor speed commands (rad/s) sent for the period starting now."""
        if self._w is None:
            self._w = tuple(float(c) for c in w_cmd_rad_s)     # first command: assume settled
        self._cmd = tuple(float(c) for c in w_cmd_rad_s)

    @property
    def estimate(self) -> EffectivenessEstimate | None:
        return self._last

    # -- internals ----------------------------------------------------------------
    def _advance_motors(self):
        a, m1, m2 = self._a, self._m1, self._m2
        xbar, w_end = [], []
        for c, w0 in zip(self._cmd, self._w):
            d = w0 - c
            xbar.append(c * c + 2.0 * c * d * m1 + d * d * m2)
            w_end.append(c + d * a)
        self._w = tuple(w_end)
        return xbar, w_end

    def _accumulate(self, omega, accel, xbar, w_end) -> bool:
        if self._omega0 is None:
            self._omega0 = self._omega_prev
            if self._omega0 is None:
                return False
        p0, q0, r0 = self._omega_prev
        p, q, r = (0.5 * (p0 + omega[0]), 0.5 * (q0 + omega[1]), 0.5 * (r0 + omega[2]))
        ix, iy, iz = self._inertia
        ka, kb, kc = self._ang_drag
        hz = sum(s * w for s, w in zip(self._spin, w_end))
        kn = self._known
        kn[0] += -q * ((iz - iy) * r + hz) - ka * p
        kn[1] += p * (hz - (ix - iz) * r) - kb * q
        kn[2] += -(iy - ix) * p * q - kc * r
        for i in range(N_ROTORS):
            self._xbar[i] += xbar[i]
            self._xnow[i] += w_end[i] * w_end[i]
        self._fz += accel[2]
        self._n += 1
        if self._n < self.config.window_periods:
            return False
        done = self._update(omega)
        self._open_window()
        self._omega0 = tuple(omega)
        return done

    def _update(self, omega) -> bool:
        cfg = self.config
        n, h = self._n, self._h
        inv_n = 1.0 / n
        xb = [x * inv_n for x in self._xbar]
        xn = [x * inv_n for x in self._xnow]
        thrust_nom = sum(self._kt[i] * xn[i] for i in range(N_ROTORS))
        if thrust_nom < cfg.thrust_gate * self._weight:
            return False
        ix, iy, iz = self._inertia
        w0 = self._omega0
        # I_nom omega' = c (U(k) + known): the factor c (nominal / true inertia) scales the
        # non-rotor torques (gyroscopic, drag) as well as the rotors'.
        c0 = self._fc.x[2]
        y = (ix * (omega[0] - w0[0]) / (n * h) - c0 * self._known[0] * inv_n,
             iy * (omega[1] - w0[1]) / (n * h) - c0 * self._known[1] * inv_n,
             iz * (omega[2] - w0[2]) / (n * h) - c0 * self._known[2] * inv_n)
        # Yaw and thrust first (rotors 5, 6 and the mass factor; the peripherals' parts as
        # estimated): a mass change found there also explains the torque rows' surprise.
        k1, k3 = self._f13.x
        k2, k4 = self._f24.x
        kp = (k1, k2, k3, k4)
        f = self._fc
        jump, jv = cfg.jump_sigma, cfg.jump_var
        f.predict((cfg.q_k, cfg.q_k, cfg.q_c), cfg.var_max)
        yaw_p = c0 * sum(self._yaw[i] * kp[i] * xb[i] for i in range(4))
        hy = (c0 * self._yaw[4] * xb[4], c0 * self._yaw[5] * xb[5], 0.0)
        yaw_residual = y[2] - yaw_p - hy[0] * f.x[0] - hy[1] * f.x[1]
        z = f.update("yaw", hy, yaw_residual, self._r_yaw, jump, jv, (0, 1))
        k5, k6, c = f.x
        t_p = sum(self._kt[i] * kp[i] * xn[i] for i in range(4))
        t56 = self._kt[4] * k5 * xn[4] + self._kt[5] * k6 * xn[5]
        ht = (c * self._kt[4] * xn[4], c * self._kt[5] * xn[5], t_p + t56)
        measured = -self._mass * self._fz * inv_n
        # A coaxial rotor cannot lose thrust without a yaw torque (their reaction torques are
        # 40 times the peripherals'): a thrust jump with a yaw jump is theirs, without one
        # it is the mass factor's. The mass factor's jump waits one window: a window that
        # straddles a coaxial fault may show its thrust before its yaw.
        residual = measured - c * (t_p + t56)
        s_thrust = math.sqrt(sum(ht[i] * sum(f.P[i][j] * ht[j] for j in range(3)) for i in range(3))
                             + self._r_thrust)
        thrust_jump = abs(residual) > jump * s_thrust
        # A thrust jump too small for its yaw torque to pass ``jump_sigma`` (beta 0.2 on a
        # coaxial rotor: thrust 14 sigma, yaw 2-4) is told apart by the yaw innovation's
        # SIZE: rotor i's loss of thrust dT comes with the yaw torque dT K'd_i / K't_i,
        # a mass change with none; the nearer hypothesis wins.
        yaw_jump = abs(z) > jump or (thrust_jump and self._coaxial_signature(residual, yaw_residual))
        if yaw_jump or not thrust_jump:
            jumpable = (0, 1)
        elif self._mass_jump_pending:
            jumpable = (2,)
        else:
            jumpable = ()
        self._mass_jump_pending = thrust_jump and not yaw_jump
        f.update("thrust", ht, residual, self._r_thrust, jump, jv, jumpable, both_ways=(2,))
        # Roll and pitch, scaled by the factor.
        g = c0
        jr = jump
        z1 = self._torque_row(self._f13, y[0], g * self._roll[0] * xb[0], g * self._roll[2] * xb[2],
                              self._r_roll, jr)
        z2 = self._torque_row(self._f24, y[1], g * self._pitch[1] * xb[1], g * self._pitch[3] * xb[3],
                              self._r_pitch, jr)
        self._surprise = max(abs(z1), abs(z2), abs(z))
        self._pin_gauge()
        return True

    def _pin_gauge(self) -> None:
        """Every row sees only c k_i: scaling all k by 1/s and c by s explains every window
        alike. Fix that freedom with the strongest rotor at k = 1 (a rotor lost or degraded is
        never the strongest; a loss common to all is the mass factor's by definition)."""
        f13, f24, fc = self._f13, self._f24, self._fc
        s = max(f13.x[0], f13.x[1], f24.x[0], f24.x[1], fc.x[0], fc.x[1])
        if not s > 0.0:
            return
        inv = 1.0 / s
        for f in (f13, f24):
            f.x[0] *= inv
            f.x[1] *= inv
            for row in f.P:
                row[0] *= inv * inv
                row[1] *= inv * inv
        scale = (inv, inv, s)
        fc.x[0] *= inv
        fc.x[1] *= inv
        fc.x[2] = min(fc.hi[2], max(fc.lo[2], fc.x[2] * s))
        for i in range(3):
            for j in range(3):
                fc.P[i][j] *= scale[i] * scale[j]

    def _coaxial_signature(self, thrust_residual: float, yaw_residual: float) -> bool:
        """Is the window's yaw innovation nearer what a coaxial rotor's share of this thrust
        innovation would have caused (rotor 5 or 6) than to none (a mass change)?"""
        return any(abs(yaw_residual - thrust_residual * self._yaw[i] / self._kt[i]) < abs(yaw_residual)
                   for i in (4, 5))

    def _torque_row(self, f: "_Filter", y: float, ha: float, hb: float, r: float, jump_sigma: float) -> float:
        """Roll or pitch: y = ha k_a + hb k_b (ha, hb already carry the scale factor)."""
        cfg = self.config
        f.predict((cfg.q_k, cfg.q_k), cfg.var_max, cfg.q_pair_anti)
        return f.update("torque", (ha, hb), y - ha * f.x[0] - hb * f.x[1], r, jump_sigma, cfg.jump_var, (0, 1))

    def _estimate(self, time_usec: int, updated: bool) -> EffectivenessEstimate:
        (k1, k3), (k2, k4), (k5, k6, c) = self._f13.x, self._f24.x, self._fc.x
        p13, p24, pc = self._f13.P, self._f24.P, self._fc.P
        var = (p13[0][0], p24[0][0], p13[1][1], p24[1][1], pc[0][0], pc[1][1])
        k = tuple(1.0 if x > 1.0 else x for x in (k1, k2, k3, k4, k5, k6))
        return EffectivenessEstimate(time_usec, k,
                                     tuple(math.sqrt(v if v > 0.0 else 0.0) for v in var), c, updated,
                                     self._surprise)
