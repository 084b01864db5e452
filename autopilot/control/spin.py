"""Relaxed-hover control: the thrust axis held while the body spins (rotors 1+3 or 2+4 lost, or one).

Owns: SpinGains and SpinController, a pure cascade for the spinning mode (issue 11):
- outer loop: a PID on the NED position error (x, y integrating only near the setpoint; z
  always, so that thrust falls below the land detector's threshold after touchdown) (the yaw reference is ignored) gives a
  desired acceleration a_des; the desired thrust axis is n_des = f / |f| with
  f = g e_z - a_des (thrust pushes along -z_B: m a = -U1 z_B + m g e_z), its horizontal
  part limited to tilt_max; the collective U1 = m f_z / cos(tilt) holds the altitude;
- inner loop: reduced-attitude LQR on x = (p, q, d_x, d_y, tau), d = R_WB^T n_des the
  desired axis in body coordinates (target (0, 0, 1)), tau the usable torque behind the
  motor lag (the controller's own first-order model of its past commands), with the one
  torque axis the remaining pair gives (mqshared/relaxed_hover.py tilt_model). In the body
  frame this model is time invariant at a constant spin rate r; its gain K(r) is read
  from a table over r (configs/controllers/spin.yaml, designed offline by
  bench/spin_gains.py with scipy) and interpolated linearly at the MEASURED r;
- yaw loop: the spin rate follows a ramp from the rate at engagement to the commanded
  rate (+-spin_rate, the direction that reduces |Iz r + h_z|, relaxed_hover.spin_sign) at
  spin_accel; U4 = k6 r_ref + Iz (r_ref' + spin_rate_gain (r_ref - r)).
Why LQR scheduled on r rather than INDI (Sun et al. 2021): the model here is good (the
same rigid-body and rotor equations as the plant, with a 20 ms motor lag the LQR
includes as a state), the only scheduling variable is r, and a table plus one
interpolation is plain, deterministic arithmetic at 250 Hz; INDI needs the angular
acceleration (a differentiated, filtered gyro) and rotor-speed feedback, which this
autopilot does not measure, and its robustness to model error is not what limits
this vehicle - the 0.39 N m of one pair's torque is.

Frames: NED world, FRD body, q_WB (w, x, y, z). Units SI.
Must not: import pymavlink, sockets or clocks, read files, or print; no numpy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from autopilot.topics import Reference, StateEstimate, Wrench
from mqshared.airframe import Airframe
from mqshared.relaxed_hover import PAIR_AXIS, spin_sign, spin_trim


def _g(lo: float, hi: float):
    return field(metadata={"min": lo, "max": hi})


@dataclass(frozen=True)
class LqrRow:
    """The LQR gains K (u = -K x, x = (p, q, d_x, d_y, tau)) at one spin rate, per torque axis."""

    spin_rate_rad_s: float = _g(-100.0, 100.0)
    roll: tuple[float, float, float, float, float] = _g(-1e4, 1e4)
    pitch: tuple[float, float, float, float, float] = _g(-1e4, 1e4)


@dataclass(frozen=True)
class LqrWeights:
    """The design weights the table was computed with (bench/spin_gains.py, checked by a test)."""

    q_rate: float = _g(0.0, 1e6)            # on p and q, (rad/s)^-2
    q_axis: float = _g(0.0, 1e6)            # on d_x and d_y
    r_torque: float = _g(1e-9, 1e6)         # on the torque command, (N m)^-2


@dataclass(frozen=True)
class SpinGains:
    spin_rate_rad_s: float = _g(1.0, 20.0)        # magnitude of the commanded spin
    spin_accel_rad_s2: float = _g(0.1, 50.0)      # spin-up ramp
    spin_rate_gain: float = _g(0.0, 100.0)        # 1/s, on the spin-rate error
    xy_kp: float = _g(0.0, 100.0)                 # 1/s^2
    xy_kd: float = _g(0.0, 100.0)                 # 1/s
    xy_ki: float = _g(0.0, 100.0)                 # 1/s^3
    z_kp: float = _g(0.0, 100.0)
    z_kd: float = _g(0.0, 100.0)
    z_ki: float = _g(0.0, 100.0)
    integral_limit_m_s: float = _g(0.0, 100.0)    # |ki * integral| bound per axis, m/s^2
    integral_zone_m: float = _g(0.0, 100.0)       # x, y integrate only while |error| is below this
    tilt_max_deg: float = _g(1.0, 45.0)
    weights: LqrWeights
    table: tuple[LqrRow, ...]


def interpolate_gains(table, r: float, axis: str) -> tuple[float, ...]:
    """K at spin rate r: linear between the table's rows (sorted by rate), held beyond its ends."""
    rows = table
    if r <= rows[0].spin_rate_rad_s:
        return getattr(rows[0], axis)
    for lo, hi in zip(rows, rows[1:]):
        if r <= hi.spin_rate_rad_s:
            s = (r - lo.spin_rate_rad_s) / (hi.spin_rate_rad_s - lo.spin_rate_rad_s)
            return tuple(a + s * (b - a) for a, b in zip(getattr(lo, axis), getattr(hi, axis)))
    return getattr(rows[-1], axis)


class SpinController:
    """The relaxed-hover cascade of the module docstring, for one loss pattern."""

    name = "spin"
    tilt_setpoint = False

    def __init__(self, airframe: Airframe, gains: SpinGains, k, torque_max_nm: float):
        rates = [row.spin_rate_rad_s for row in gains.table]
        if len(rates) < 2 or any(b <= a for a, b in zip(rates, rates[1:])):
            raise ValueError("spin gains: the table needs at least two rows in increasing spin rate")
        trim = spin_trim(airframe, tuple(k), 0.0)
        if trim is None or len(trim.axes) != 1:
            raise ValueError("spin controller: needs exactly one usable peripheral pair "
                             f"(effectiveness {tuple(k)!r})")
        self.axis = trim.axes[0]
        self.gains = gains
        self.spin_sign = spin_sign(trim)
        self.spin_rate_cmd_rad_s = self.spin_sign * gains.spin_rate_rad_s
        self._m = airframe.mass_kg
        self._g = airframe.gravity_m_s2
        self._iz = airframe.inertia_kg_m2[2]
        self._k6 = airframe.angular_drag_n_m_s_rad[2]
        self._tau = airframe.rotors.time_constant_s
        self._torque_max = torque_max_nm
        self._tan_tilt = math.tan(math.radians(gains.tilt_max_deg))
        self.reset()

    def reset(self, spin_rate_rad_s: float = 0.0) -> None:
        """Start (again) from the measured spin rate: integrals, torque model and ramp cleared."""
        self._i = [0.0, 0.0, 0.0]
        self._torque = 0.0           # the lagged torque the motors give (model)
        self._u = 0.0                # the last torque command
        self.r_ref = float(spin_rate_rad_s)
        self._diag = {}

    def update(self, t_s: float, dt_s: float, est: StateEstimate, ref: Reference) -> Wrench:
        gn = self.gains
        qw, qx, qy, qz = est.q_WB
        # columns of R_WB: x_B, y_B, z_B in NED
        r00, r10, r20 = 1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy + qw * qz), 2.0 * (qx * qz - qw * qy)
        r01, r11, r21 = 2.0 * (qx * qy - qw * qz), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (qy * qz + qw * qx)
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)
        # outer loop: PID on position -> desired acceleration (NED)
        acc = []
        for j, (kp, kd, ki) in enumerate(((gn.xy_kp, gn.xy_kd, gn.xy_ki), (gn.xy_kp, gn.xy_kd, gn.xy_ki),
                                          (gn.z_kp, gn.z_kd, gn.z_ki))):
            e = est.p_W_m[j] - ref.p_W_m[j]
            de = est.v_W_m_s[j] - ref.v_W_m_s[j]
            if ki > 0.0 and (j == 2 or -gn.integral_zone_m < e < gn.integral_zone_m):
                lim = gn.integral_limit_m_s / ki
                v = self._i[j] + e * dt_s
                self._i[j] = lim if v > lim else -lim if v < -lim else v
            acc.append(ref.a_W_m_s2[j] - kp * e - kd * de - ki * self._i[j])
        fx, fy, fz = -acc[0], -acc[1], self._g - acc[2]
        fz = fz if fz > 0.3 * self._g else 0.3 * self._g
        horiz = math.sqrt(fx * fx + fy * fy)
        lim = fz * self._tan_tilt
        if horiz > lim:
            fx, fy = fx * lim / horiz, fy * lim / horiz
        norm = math.sqrt(fx * fx + fy * fy + fz * fz)
        nx, ny, nz = fx / norm, fy / norm, fz / norm
        # the desired axis in body coordinates (R^T n_des): x, y components
        dx = r00 * nx + r10 * ny + r20 * nz
        dy = r01 * nx + r11 * ny + r21 * nz
        p, q, r = est.omega_B_rad_s
        # the torque the motors give now, after the last command held over dt (first-order lag)
        a = math.exp(-dt_s / self._tau) if self._tau > 0.0 else 0.0
        self._torque = self._u + (self._torque - self._u) * a
        k = interpolate_gains(gn.table, r, self.axis)
        u = -(k[0] * p + k[1] * q + k[2] * dx + k[3] * dy + k[4] * self._torque)
        tm = self._torque_max
        u = tm if u > tm else -tm if u < -tm else u
        self._u = u
        thrust = self._m * fz / (cos_tilt if cos_tilt > 0.7 else 0.7)
        # yaw loop: the spin-up ramp and the rate held
        target = self.spin_rate_cmd_rad_s
        step = gn.spin_accel_rad_s2 * dt_s
        ramp = 0.0
        if self.r_ref < target - step:
            self.r_ref += step
            ramp = gn.spin_accel_rad_s2
        elif self.r_ref > target + step:
            self.r_ref -= step
            ramp = -gn.spin_accel_rad_s2
        else:
            self.r_ref = target
        yaw = self._k6 * self.r_ref + self._iz * (ramp + gn.spin_rate_gain * (self.r_ref - r))
        self._diag = {"spin_r_ref": self.r_ref, "n_des_x": nx, "n_des_y": ny,
                      "axis_err": math.sqrt(dx * dx + dy * dy), "torque_cmd": u}
        roll, pitch = (u, 0.0) if self.axis == "roll" else (0.0, u)
        return Wrench(thrust, roll, pitch, yaw)

    def adapt(self) -> None:
        """No adaptive law (the Controller protocol's hook)."""

    def set_gains(self, gains: SpinGains) -> None:
        self.gains = gains
        self.spin_rate_cmd_rad_s = self.spin_sign * gains.spin_rate_rad_s
        self._tan_tilt = math.tan(math.radians(gains.tilt_max_deg))

    def diagnostics(self) -> dict[str, float]:
        return dict(self._diag)


__all__ = ["LqrRow", "LqrWeights", "PAIR_AXIS", "SpinController", "SpinGains", "interpolate_gains"]
