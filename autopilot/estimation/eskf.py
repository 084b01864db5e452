"""The navigation filter (``--estimator ekf``): an error-state (multiplicative) extended Kalman filter.

Owns: the nominal state (q_WB, v_W, p_W, gyro bias b_g, accel bias b_a), its 15-state
error covariance P, the innovation gates and their counters, and the
health record (EstimatorHealth) the wiring turns into ESTIMATOR_STATUS / EKF_STATUS_REPORT.
The structure follows PX4 ECL/EKF2 (error-state, IMU-driven prediction, sequential
scalar fusion, chi-square gates, resets after a timeout of rejections):

- error state dx = (dtheta_W 0:3, dv_W 3:6, dp_W 6:9, db_g 9:12, db_a 12:15):
  the attitude error is a rotation of the WORLD frame, R_true = exp([dtheta]x) R_est,
  so its Jacobian has no [omega]x term and a fast spin costs it no accuracy;
- mean: every HIL_SENSOR, q <- q (x) exp((gyro - b_g) dt) (exact for a constant rate),
  v <- v + (R (accel - b_a) + g e3) dt with R averaged over the step, p by trapezoid;
- covariance: every ``cov_period_s`` on the IMU deltas accumulated since (EKF2 does
  this at 100 Hz): dtheta' = -R db_g, dv' = -[R f]x dtheta - R db_a, dp' = dv, with the
  integrals of R dt and R f dt over the interval; P <- F P F^T + Q;
- fusion, one scalar at a time: GPS position N, E and velocity N, E, D, baro height,
  magnetometer heading. The baro is the height reference, as in EKF2 (EKF2_HGT_REF):
  p_D = -(baro height - its value when the origin was set), so the height is relative
  to the start and GPS altitude noise (0.5 m) never reaches it. The GPS height is only
  gated against p_D plus the mean GPS-minus-filter offset, and is fused in the baro's
  place (with that offset) while the baro is stuck; magnetometer heading (the field levelled by the estimated tilt; H on dtheta_z only, so magnetic
  errors never tilt the estimate). No delay compensation: the sim stamps GPS with the
  time it was sampled and sends it at once (sim/sensors.py).
- gates: innovation^2 / S against ``innov_gate_sigma``^2 (a chi-square test, 1 dof);
  the test ratio innovation^2 / (gate^2 S) is reported; rejections are counted. A GPS
  position / velocity / height rejected for ``reset_timeout_s`` with self-consistent
  innovations (each within the gate of the last: a real jump, not garbage) is reset to
  the measurement, and so is the baro height reference; each reset is queued in ``events()`` (the
  wiring sends it as STATUSTEXT). The heading is never reset to the magnetometer: a
  disturbed field stays rejected. A baro repeating its value exactly for
  ``baro_stuck_s`` is declared stuck and not fused until it changes.

Determinism: products are elementwise numpy multiplies and add.reduce, or plain
floats; no BLAS, no numpy transcendental ufuncs (python math only).
Frames: NED world about ``origin``, FRD body; SI units.
Must not: import pymavlink, sockets or clocks, read files, or print.
"""
from __future__ import annotations

import math

import numpy as np

from autopilot.estimation.alignment import StaticAlignment
from autopilot.estimation.config import EstimatorConfig
from autopilot.estimation.imu_clock import imu_step
from autopilot.estimation.position import pressure_altitude_m
from autopilot.topics import EstimatorHealth, GpsSample, GroundTruth, SensorSample, StateEstimate
from mqshared.geo import GeoOrigin
from mqshared.rotations import euler_from_quat, euler_rates_from_body_rates, wrap_pi

N_STATES = 15
TH, VEL, POS, BG, BA = 0, 3, 6, 9, 12
# Measurement channels (innovation gates, counters, reset timers).
CHANNELS = ("gps_pn", "gps_pe", "gps_pd", "gps_vn", "gps_ve", "gps_vd", "baro", "mag_hdg")
GPS_PN, GPS_PE, GPS_PD, GPS_VN, GPS_VE, GPS_VD, BARO, MAG = range(len(CHANNELS))
_RESET_LABEL = ("position N", "position E", "height", "velocity N", "velocity E", "velocity D")
# Longest interval one IMU sample is integrated over (s); longer gaps are lost samples.
_MAX_DT_S = 0.05


def _transition_rows(T: float, acc_R, acc_f) -> np.ndarray:
    """Rows 0..8 of the error-state transition F over one covariance interval (rows 9..14,
    the biases, are the identity's). With SR the integral of R dt and SF = -[integral of
    R f dt]x: dtheta' = -SR db_g, dv' = SF dtheta - SR db_a, and dp' = dv integrated over
    the interval, T dv + (T/2) (SF dtheta - SR db_a)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = acc_R
    fx, fy, fz = acc_f
    h, nh = 0.5 * T, -0.5 * T
    return np.array((
        (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -r00, -r01, -r02, 0.0, 0.0, 0.0),
        (0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -r10, -r11, -r12, 0.0, 0.0, 0.0),
        (0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -r20, -r21, -r22, 0.0, 0.0, 0.0),
        (0.0, fz, -fy, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -r00, -r01, -r02),
        (-fz, 0.0, fx, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -r10, -r11, -r12),
        (fy, -fx, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -r20, -r21, -r22),
        (0.0, h * fz, h * -fy, T, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, nh * r00, nh * r01, nh * r02),
        (h * -fz, 0.0, h * fx, 0.0, T, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, nh * r10, nh * r11, nh * r12),
        (h * fy, h * -fx, 0.0, 0.0, 0.0, T, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, nh * r20, nh * r21, nh * r22)))


def _propagate(F9: np.ndarray, P: np.ndarray) -> np.ndarray:
    """F P F^T for F = rows F9 over the identity's last six: the sums matmul_exact made of
    the full F (F P summed left to right over j, (F P) F^T by numpy's pairwise sum over k),
    without the products by the identity rows (the same bits, but the sign of an exact
    zero). Elementwise products and add.reduce, no BLAS: the same bits on every CPU."""
    FP = np.concatenate(((F9[:, :, None] * P[None, :, :]).sum(axis=1), P[9:]))
    return np.concatenate(((FP[:, None, :] * F9[None, :, :]).sum(axis=2), FP[:, 9:]), axis=1)


def _rot(q):
    qw, qx, qy, qz = q
    xx, yy, zz = qx * qx, qy * qy, qz * qz
    xy, xz, yz, wx, wy, wz = qx * qy, qx * qz, qy * qz, qw * qx, qw * qy, qw * qz
    return (1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy),
            2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx),
            2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy))


class ErrorStateEkf:
    """Error-state EKF from HIL_SENSOR and HIL_GPS. See autopilot.estimation for the interface."""

    name = "ekf"

    def __init__(self, config: EstimatorConfig):
        self.config = config
        self.reset()

    def configure(self, config: EstimatorConfig) -> None:
        """Apply new tuning (PARAM_SET of an EKF_* parameter); the state is kept."""
        self.config = config

    def reset(self) -> None:
        """Forget everything; the next samples re-initialise."""
        self._t_usec: int | None = None
        self._alignment = StaticAlignment()
        self._att_init = False
        self._origin: GeoOrigin | None = None
        self._origin_sums = [0.0, 0.0, 0.0]
        self._origin_n = 0
        self._baro_sum = 0.0
        self._baro_n = 0
        self._baro_ref_m: float | None = None
        self._baro_last: float | None = None
        self._baro_same_s = 0.0
        self.baro_stuck = False
        self._gps_msg_usec: int | None = None
        self._gps_ahead: GpsSample | None = None
        self._last_gps_usec: int | None = None
        self.q = (1.0, 0.0, 0.0, 0.0)
        self._R = _rot(self.q)
        self.v = [0.0, 0.0, 0.0]
        self.p = [0.0, 0.0, 0.0]
        self.bg = [0.0, 0.0, 0.0]
        self.ba = [0.0, 0.0, 0.0]
        self._gps_hgt_offset_m: float | None = None
        self.omega_B = (0.0, 0.0, 0.0)
        self.P = np.zeros((N_STATES, N_STATES))
        self._acc_T = 0.0
        self._acc_R = [0.0] * 9
        self._acc_f = [0.0, 0.0, 0.0]
        self._queue: list[tuple[int, int, float, float]] = []
        self.test_ratio = [0.0] * len(CHANNELS)
        self.innov = [0.0] * len(CHANNELS)
        self.rejected = [0] * len(CHANNELS)
        self.accepted = [0] * len(CHANNELS)
        self._reject_since: list[int | None] = [None] * len(CHANNELS)
        self._last_rejected: list[float | None] = [None] * len(CHANNELS)
        self.resets = 0
        self._events: list[str] = []
        self._est: StateEstimate | None = None

    # ---------------------------------------------------------------- interface

    @property
    def origin(self) -> GeoOrigin | None:
        return self._origin

    @property
    def ready(self) -> bool:
        """Initialised, origin set, and the horizontal accuracy within ``pos_accuracy_max_m``."""
        return (self._att_init and self._origin is not None
                and self.pos_horiz_accuracy_m <= self.config.pos_accuracy_max_m)

    @property
    def pos_horiz_accuracy_m(self) -> float:
        """1-sigma horizontal position accuracy, sqrt(var_N + var_E), as of the last
        covariance prediction (at most ``cov_period_s`` old)."""
        item = self.P.item               # a Python float: cheaper to add than numpy's scalar
        return math.sqrt(max(0.0, item(POS, POS) + item(POS + 1, POS + 1)))

    @property
    def pos_vert_accuracy_m(self) -> float:
        return math.sqrt(max(0.0, self.P.item(POS + 2, POS + 2)))

    @property
    def gyro_bias_B_rad_s(self) -> tuple[float, float, float]:
        return tuple(self.bg)

    def on_truth(self, truth: GroundTruth) -> None:
        """Ground truth is not used by this estimator."""

    def events(self) -> list[str]:
        """Resets and detections since the last call (STATUSTEXT for the wiring)."""
        ev, self._events = self._events, []
        return ev

    def on_sensor(self, s: SensorSample) -> None:
        t = s.time_usec
        went_back, dt = imu_step(self._t_usec, t, _MAX_DT_S)
        if went_back:
            self.reset()
        self._t_usec = t
        self._est = None
        if dt is None:
            return
        if not self._att_init:
            self._accumulate_init(s, dt)
            if s.baro_fresh and self._origin is None:     # the baro reference averages from t = 0
                self._baro_sum += pressure_altitude_m(s.abs_pressure_hpa)
                self._baro_n += 1
            return
        self._predict_mean(s.gyro_B_rad_s, s.accel_B_m_s2, dt)
        ahead = self._gps_ahead
        if ahead is not None and ahead.time_usec <= t:
            self._gps_ahead = None
            self._on_fix(ahead)
        if s.mag_fresh:
            self._measure_heading(s.mag_B_gauss)
        if s.baro_fresh:
            self._on_baro(pressure_altitude_m(s.abs_pressure_hpa), dt)
        if self._acc_T >= self.config.cov_period_s:
            self._filter_update()

    def on_gps(self, g: GpsSample) -> None:
        """A fix stamped ahead of the IMU (HIL_GPS before its HIL_SENSOR in one datagram) is
        held until the mean reaches its time, so it is compared with the state it measured."""
        c = self.config
        if g.fix_type < c.gps_min_fix_type or self._t_usec is None or g.time_usec == self._gps_msg_usec:
            return
        self._gps_msg_usec = g.time_usec
        if g.time_usec > self._t_usec and self._att_init:
            self._gps_ahead = g
            return
        self._on_fix(g)

    def _on_fix(self, g: GpsSample) -> None:
        c = self.config
        if not self._att_init:
            if self._origin is None:           # the vehicle sits at home: fixes count already
                self._collect_origin(g)
            return
        vn, ve, vd = g.vel_N_m_s
        sv2 = c.gps_vel_sigma_m_s ** 2
        q = self._queue
        q.append((GPS_VN, VEL, vn - self.v[0], sv2))
        q.append((GPS_VE, VEL + 1, ve - self.v[1], sv2))
        q.append((GPS_VD, VEL + 2, vd - self.v[2], sv2))
        if self._origin is None:
            self._collect_origin(g)
            return
        n, e, d = self._origin.to_ned(g.lat_deg, g.lon_deg, g.alt_msl_m)
        sh2, sv2 = c.gps_pos_h_sigma_m ** 2, c.gps_pos_v_sigma_m ** 2
        q.append((GPS_PN, POS, n - self.p[0], sh2))
        q.append((GPS_PE, POS + 1, e - self.p[1], sh2))
        self._gps_height(d, sv2)
        self._last_gps_usec = self._t_usec

    def estimate(self) -> StateEstimate | None:
        """None until the attitude is initialised; ``valid`` is ``ready``."""
        if not self._att_init:
            return None
        if self._est is None:
            euler = euler_from_quat(self.q)
            self._est = StateEstimate(
                time_usec=self._t_usec, p_W_m=tuple(self.p), v_W_m_s=tuple(self.v), q_WB=self.q,
                euler_rad=euler, euler_rate_rad_s=euler_rates_from_body_rates(euler, self.omega_B),
                omega_B_rad_s=self.omega_B, valid=self.ready)
        return self._est

    def health(self) -> EstimatorHealth | None:
        """Accuracies, test ratios and flags for ESTIMATOR_STATUS / EKF_STATUS_REPORT."""
        if not self._att_init:
            return None
        var = self.P.diagonal().tolist()     # Python floats, read one by one below
        c = self.config
        gps_age = (None if self._last_gps_usec is None
                   else (self._t_usec - self._last_gps_usec) * 1e-6)
        gps_ok = gps_age is not None and gps_age <= c.pos_valid_timeout_s
        baro_ok = self._baro_ref_m is not None and not self.baro_stuck
        r = self.test_ratio
        return EstimatorHealth(
            time_usec=self._t_usec,
            attitude_ok=math.sqrt(var[0] + var[1]) < math.radians(c.att_converged_deg),
            vel_horiz_ok=gps_ok, vel_vert_ok=gps_ok or baro_ok, pos_horiz_ok=self.ready,
            pos_vert_ok=baro_ok or gps_ok,
            gps_glitch=self._reject_since[GPS_PN] is not None or self._reject_since[GPS_PE] is not None,
            baro_fault=self.baro_stuck,
            mag_fault=self._reject_since[MAG] is not None,
            vel_ratio=max(r[GPS_VN], r[GPS_VE], r[GPS_VD]),
            pos_horiz_ratio=max(r[GPS_PN], r[GPS_PE]),
            pos_vert_ratio=max(r[GPS_PD], r[BARO]),
            mag_ratio=r[MAG],
            vel_variance=var[VEL] + var[VEL + 1] + var[VEL + 2],
            pos_horiz_accuracy_m=math.sqrt(max(0.0, var[POS] + var[POS + 1])),
            pos_vert_accuracy_m=math.sqrt(max(0.0, var[POS + 2])),
            vel_accuracy_m_s=math.sqrt(max(0.0, var[VEL] + var[VEL + 1])),
            yaw_accuracy_rad=math.sqrt(max(0.0, var[2])),
            rejected=tuple(self.rejected), resets=self.resets)

    # ---------------------------------------------------------------- prediction

    def _predict_mean(self, gyro, accel, dt: float) -> None:
        bg, ba = self.bg, self.ba
        wx, wy, wz = gyro[0] - bg[0], gyro[1] - bg[1], gyro[2] - bg[2]
        self.omega_B = (wx, wy, wz)
        rate = math.sqrt(wx * wx + wy * wy + wz * wz)
        half = 0.5 * rate * dt
        if rate > 0.0:
            c, k = math.cos(half), math.sin(half) / rate
        else:
            c, k = 1.0, 0.5 * dt
        ux, uy, uz = wx * k, wy * k, wz * k
        qw, qx, qy, qz = self.q
        nw = qw * c - qx * ux - qy * uy - qz * uz
        nx = qx * c + qw * ux + qy * uz - qz * uy
        ny = qy * c + qw * uy - qx * uz + qz * ux
        nz = qz * c + qw * uz + qx * uy - qy * ux
        s = 1.0 / math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
        self.q = (nw * s, nx * s, ny * s, nz * s)
        R0 = self._R
        R1 = self._R = _rot(self.q)
        # Mean rotation over the step (first order in |omega dt|), and its integral.
        hdt = 0.5 * dt
        self._acc_R = [s + (a + b) * hdt for s, a, b in zip(self._acc_R, R0, R1)]
        m00, m01, m02, m10, m11, m12, m20, m21, m22 = [0.5 * (a + b) for a, b in zip(R0, R1)]
        fx, fy, fz = accel[0] - ba[0], accel[1] - ba[1], accel[2] - ba[2]
        ax = m00 * fx + m01 * fy + m02 * fz
        ay = m10 * fx + m11 * fy + m12 * fz
        az = m20 * fx + m21 * fy + m22 * fz
        v, p = self.v, self.p
        g = self.config.gravity_m_s2
        dvx, dvy, dvz = ax * dt, ay * dt, (az + g) * dt
        p[0] += (v[0] + 0.5 * dvx) * dt
        p[1] += (v[1] + 0.5 * dvy) * dt
        p[2] += (v[2] + 0.5 * dvz) * dt
        v[0] += dvx
        v[1] += dvy
        v[2] += dvz
        f = self._acc_f
        f[0] += ax * dt
        f[1] += ay * dt
        f[2] += az * dt
        self._acc_T += dt

    def _predict_covariance(self) -> None:
        """P <- F P F^T + Q over the IMU interval accumulated since the last call."""
        T = self._acc_T
        if T <= 0.0:
            return
        c = self.config
        P = _propagate(_transition_rows(T, self._acc_R, self._acc_f), self.P)
        qg = c.gyro_noise_rad_s_rthz ** 2 * T
        qa = c.imu_accel_noise_m_s2_rthz ** 2 * T
        qp = qa * T * T / 3.0
        qbg = c.gyro_bias_rw_rad_s2_rthz ** 2 * T
        qba = c.accel_bias_rw_m_s3_rthz ** 2 * T
        P.reshape(-1)[::N_STATES + 1] += np.array((qg, qg, qg, qa, qa, qa, qp, qp, qp,
                                                   qbg, qbg, qbg, qba, qba, qba))
        self.P = 0.5 * (P + P.T)
        self._acc_T = 0.0
        self._acc_R = [0.0] * 9
        self._acc_f = [0.0, 0.0, 0.0]

    # ---------------------------------------------------------------- fusion

    def _gate(self, ch: int, innov: float, S: float) -> bool:
        """The chi-square test (1 dof) of one innovation; records its ratio; True = pass."""
        ratio = innov * innov / (self.config.innov_gate_sigma ** 2 * S)
        self.test_ratio[ch] = ratio
        self.innov[ch] = innov
        return ratio <= 1.0

    def _filter_update(self) -> None:
        """The covariance prediction, then the measurements queued since, in arrival order.

        Each innovation was formed when its measurement came (against the nominal state
        then); the error estimate dx that earlier fusions of this update added is taken off
        it (H = e_idx: dx[idx]), and dx goes into the nominal state once, at the end. The
        error state changes slowly, so a delay of up to ``cov_period_s`` costs nothing.
        """
        self._predict_covariance()
        queue, self._queue = self._queue, []
        if not queue:
            return
        dx = np.zeros(N_STATES)
        for ch, idx, innov, r_var in queue:
            innov -= dx.item(idx)
            fused = self._fuse(ch, idx, innov, r_var, dx)
            prev, self._last_rejected[ch] = self._last_rejected[ch], None if fused else innov
            if fused:
                continue
            if ch == MAG:
                continue                       # the heading is never reset to the magnetometer
            if prev is not None and abs(innov - prev) > self.config.innov_gate_sigma * math.sqrt(2.0 * r_var):
                self._reject_since[ch] = self._t_usec   # not the last one's jump again: garbage
                continue
            if (self._t_usec - self._reject_since[ch]) * 1e-6 < self.config.reset_timeout_s:
                continue
            self._reject_since[ch] = None
            self.resets += 1
            if ch == BARO:
                self._baro_ref_m -= innov      # the baro re-referenced to the filter's height
                self._events.append(f"EKF: baro reference reset by {innov:+.1f} m")
                continue
            self._reset_state(idx, innov + dx.item(idx), r_var)
            dx[idx] = 0.0
            self._events.append(f"EKF: {_RESET_LABEL[ch]} reset by {innov:+.1f} "
                                f"after {self.config.reset_timeout_s:g} s rejected")
        self._inject(dx.tolist())

    def _fuse(self, ch: int, idx: int, innov: float, r_var: float, dx: np.ndarray) -> bool:
        """Fuse one scalar measurement of state idx (H = e_idx) into P and the error estimate
        dx (in place); False if gated out."""
        P = self.P
        PHt = P[:, idx]
        S = P.item(idx, idx) + r_var          # Python floats: cheaper than numpy's scalars
        if not self._gate(ch, innov, S):
            self.rejected[ch] += 1
            if self._reject_since[ch] is None:
                self._reject_since[ch] = self._t_usec
            return False
        self.accepted[ch] += 1
        self._reject_since[ch] = None
        # P <- P - PHt PHt^T / S: the product is formed symmetric to the bit.
        inv_s = 1.0 / S
        self.P = P - (PHt[:, None] * PHt[None, :]) * inv_s
        dx += PHt * (innov * inv_s)
        return True

    def _inject(self, dx) -> None:
        """Move the error estimate dx into the nominal state (the error becomes zero)."""
        hx, hy, hz = 0.5 * dx[0], 0.5 * dx[1], 0.5 * dx[2]
        qw, qx, qy, qz = self.q
        # q <- exp(dtheta) (x) q (world-frame error).
        nw = qw - hx * qx - hy * qy - hz * qz
        nx = qx + hx * qw + hy * qz - hz * qy
        ny = qy - hx * qz + hy * qw + hz * qx
        nz = qz + hx * qy - hy * qx + hz * qw
        s = 1.0 / math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
        self.q = (nw * s, nx * s, ny * s, nz * s)
        self._R = _rot(self.q)
        for i in range(3):
            self.v[i] += dx[VEL + i]
            self.p[i] += dx[POS + i]
            self.bg[i] += dx[BG + i]
            self.ba[i] += dx[BA + i]
        bmax = self.config.gyro_bias_max_rad_s
        self.bg = [min(bmax, max(-bmax, b)) for b in self.bg]
        self._est = None

    def _reset_state(self, idx: int, delta: float, var: float) -> None:
        """Set state idx to its measurement (nominal + delta) with variance var, uncorrelated
        (the error estimate of this update for idx is dropped by the caller)."""
        if idx >= POS:
            self.p[idx - POS] += delta
        else:
            self.v[idx - VEL] += delta
        P = self.P
        P[idx, :] = 0.0
        P[:, idx] = 0.0
        P[idx, idx] = var
        self._est = None

    def _measure_heading(self, mag_B) -> None:
        """Heading of the field levelled by the estimated tilt, against the estimated yaw."""
        phi, theta, psi = euler_from_quat(self.q)
        mx, my, mz = mag_B
        sp, cp, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
        mx_l = ct * mx + st * sp * my + st * cp * mz
        my_l = cp * my - sp * mz
        if mx_l * mx_l + my_l * my_l <= 0.0:
            return
        psi_m = math.radians(self.config.mag_declination_deg) - math.atan2(my_l, mx_l)
        self._queue.append((MAG, TH + 2, wrap_pi(psi_m - psi),
                            math.radians(self.config.mag_heading_sigma_deg) ** 2))

    def _on_baro(self, h_m: float, dt: float) -> None:
        c = self.config
        if h_m == self._baro_last:
            self._baro_same_s += dt
            if self._baro_same_s >= c.baro_stuck_s and not self.baro_stuck:
                self.baro_stuck = True
                self._events.append(f"EKF: baro stuck at {h_m:.2f} m, not fused")
        else:
            if self.baro_stuck:
                self._events.append("EKF: baro moving again, fused")
            self.baro_stuck = False
            self._baro_same_s = 0.0
        self._baro_last = h_m
        if self._origin is None:
            self._baro_sum += h_m
            self._baro_n += 1
            return
        if self.baro_stuck:
            return
        if self._baro_ref_m is None:
            self._baro_ref_m = h_m + self.p[2]
        # The baro measures p_D = -(h - h_ref).
        self._queue.append((BARO, POS + 2, -(h_m - self._baro_ref_m) - self.p[2], c.baro_sigma_m ** 2))

    def _gps_height(self, d_m: float, r_var: float) -> None:
        """GPS height: gated against p_D + offset; fused only in place of a stuck or missing baro."""
        pd = self.p[2]
        off = self._gps_hgt_offset_m
        if off is None:
            off = self._gps_hgt_offset_m = d_m - pd
        innov = d_m - off - pd
        if self._baro_ref_m is not None and not self.baro_stuck:
            if self._gate(GPS_PD, innov, self.P.item(POS + 2, POS + 2) + r_var):
                self._reject_since[GPS_PD] = None
                # The offset follows slowly (one ``gps_hgt_offset_gain`` of each innovation).
                self._gps_hgt_offset_m = off + innov * self.config.gps_hgt_offset_gain
            else:
                self.rejected[GPS_PD] += 1
            return
        self._queue.append((GPS_PD, POS + 2, innov, r_var))

    # ---------------------------------------------------------------- initialisation

    def _accumulate_init(self, s: SensorSample, dt: float) -> None:
        c = self.config
        a = self._alignment.add(s, dt, c)
        if a is None:
            return
        self.q = a.q_WB
        self._R = _rot(self.q)
        still = a.gyro_bias_B_rad_s is not None
        self.bg = list(a.gyro_bias_B_rad_s) if still else [0.0, 0.0, 0.0]
        tilt = math.radians(c.init_tilt_sigma_deg) ** 2
        yaw = math.radians(c.init_yaw_sigma_deg if a.has_mag else 180.0) ** 2
        sbg = (c.gyro_bias_max_rad_s / 10.0 if still else c.gyro_bias_max_rad_s) ** 2
        diag = ([tilt, tilt, yaw] + [c.init_vel_sigma_m_s ** 2] * 3 + [c.init_pos_sigma_m ** 2] * 3
                + [sbg] * 3 + [c.accel_bias_prior_sigma_m_s2 ** 2] * 3)
        self.P = np.diag(np.array(diag))
        self._att_init = True

    def _collect_origin(self, g: GpsSample) -> None:
        sums = self._origin_sums
        sums[0] += g.lat_deg
        sums[1] += g.lon_deg
        sums[2] += g.alt_msl_m
        self._origin_n += 1
        c = self.config
        if self._origin_n < c.origin_fixes:
            return
        n = self._origin_n
        self._origin = GeoOrigin(sums[0] / n, sums[1] / n, sums[2] / n)
        if self._baro_n:
            self._baro_ref_m = self._baro_sum / self._baro_n
        # The vehicle sat still at home while the fixes were averaged: it is at the origin,
        # known as well as the mean of n fixes is.
        root_n = math.sqrt(n)
        self.p = [0.0, 0.0, 0.0]
        self._gps_hgt_offset_m = 0.0      # the origin is the GPS mean where p_D = 0
        P = self.P
        # The height is the baro's, relative to here: known to the baro's averaged noise.
        h_sigma = (c.baro_sigma_m / math.sqrt(self._baro_n) if self._baro_n
                   else c.gps_pos_v_sigma_m / root_n)
        for i, sigma in ((POS, c.gps_pos_h_sigma_m / root_n), (POS + 1, c.gps_pos_h_sigma_m / root_n),
                         (POS + 2, h_sigma)):
            P[i, :] = 0.0
            P[:, i] = 0.0
            P[i, i] = sigma * sigma
        self._last_gps_usec = self._t_usec
