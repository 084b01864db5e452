"""The complementary estimator (``--estimator complementary``, the baseline): attitude filter + per-axis position/velocity filters.

Owns: initialisation and the wiring between the two filters of this package.
- Attitude (attitude.py): gyro propagation, tilt from gravity (no GPS) or from GPS
  velocity changes (GPS), heading from the magnetometer, gyro bias. It starts from
  the accelerometer and magnetometer averaged over ``init_time_s`` (the vehicle is on
  the ground); the gyro average is the initial bias when the vehicle was still.
- Position/velocity (position.py): one Kalman filter per NED axis driven by the
  world-frame acceleration R f_B + g e3, fusing GPS position and velocity and baro
  altitude, with an acceleration-error state per axis (the accelerometer bias in z).
- The local NED origin is the mean of the first ``origin_fixes`` 3-D GPS fixes; the
  baro is referenced to it with the baro altitudes averaged over the same window.

It is a set of decoupled filters, not one joint EKF: a joint 15-state filter needs a
15 x 15 covariance product per step, thousands of multiply-adds, far over the ~20 us
per step that 20x real time at 250 Hz leaves the estimator in Python; these take ~13 us.

Missing sensors: without GPS it predicts only (and reports invalid after
``pos_valid_timeout_s``); the attitude then coasts on the gyro for ``att_gps_coast_s``
before it trusts gravity for tilt again (attitude.py says why). Without baro the
vertical channel uses GPS alone; without a magnetometer the heading starts at 0 and
is integrated from the gyro.
A repeated HIL_SENSOR or HIL_GPS (same time_usec, a lockstep resend) is ignored; time
going backwards (the sim restarted) resets the estimator.

Frames: NED world about ``origin``, FRD body; SI units.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math

from autopilot.estimation.alignment import StaticAlignment
from autopilot.estimation.attitude import TILT_GPS, TILT_GRAVITY, TILT_NONE, AttitudeFilter
from autopilot.estimation.config import EstimatorConfig
from autopilot.estimation.imu_clock import imu_step
from autopilot.estimation.position import AxisFilter, pressure_altitude_m
from autopilot.topics import GpsSample, GroundTruth, SensorSample, StateEstimate
from mqshared.geo import GeoOrigin
from mqshared.rotations import euler_from_quat, euler_rates_from_body_rates

# Longest interval one IMU sample is integrated over (s); longer gaps are lost samples.
_MAX_DT_S = 0.05
# Time constant (s) of the low-passed attitude correction error used for "converged".
_CONV_TAU_S = 0.5
# Measurement channels, for the innovation-gate rejection counts (velocity ones last).
_BARO, _GPS_N, _GPS_E, _GPS_D, _GPS_VN, _GPS_VE, _GPS_VD = range(7)


class ComplementaryEstimator:
    """Estimator from HIL_SENSOR and HIL_GPS. See autopilot.estimation for the interface."""

    name = "complementary"

    def __init__(self, config: EstimatorConfig):
        self.config = config
        self.attitude = AttitudeFilter(*self._attitude_args(config))
        self.axes = (AxisFilter(config.accel_noise_m_s2_rthz, config.accel_bias_rw_xy_m_s3_rthz),
                     AxisFilter(config.accel_noise_m_s2_rthz, config.accel_bias_rw_xy_m_s3_rthz),
                     AxisFilter(config.accel_noise_m_s2_rthz, config.accel_bias_rw_z_m_s3_rthz))
        self.reset()

    @staticmethod
    def _attitude_args(c: EstimatorConfig) -> tuple:
        return (c.att_kp_tilt, c.att_kp_yaw, c.att_ki_bias, math.radians(c.att_bias_err_max_deg),
                c.att_accel_gate, c.gravity_m_s2, math.radians(c.mag_declination_deg),
                c.gyro_bias_max_rad_s)

    def configure(self, config: EstimatorConfig) -> None:
        """Apply new tuning (e.g. after PARAM_SET of an EKF_* parameter); the state is kept."""
        self.config = config
        self.attitude.configure(*self._attitude_args(config))
        for axis, rw in zip(self.axes, (config.accel_bias_rw_xy_m_s3_rthz,
                                        config.accel_bias_rw_xy_m_s3_rthz,
                                        config.accel_bias_rw_z_m_s3_rthz)):
            axis.configure(config.accel_noise_m_s2_rthz, rw)

    def reset(self) -> None:
        """Forget everything: origin, attitude, filters. The next samples re-initialise."""
        self._t_usec: int | None = None
        self._alignment = StaticAlignment()
        self._att_init = False
        self._att_converged = False
        self._conv_err = math.inf
        self._origin: GeoOrigin | None = None
        self._origin_sums = [0.0, 0.0, 0.0]
        self._origin_n = 0
        self._baro_sum = 0.0
        self._baro_n = 0
        self._baro_ref_m: float | None = None
        self._rejects = [0] * 7
        self._gps_msg_usec: int | None = None
        self._last_gps_usec: int | None = None
        self._last_gps_vel: tuple[float, float, float] | None = None
        self._dv_W = [0.0, 0.0, 0.0]
        self._dv_T = 0.0
        self._est: StateEstimate | None = None

    @property
    def origin(self) -> GeoOrigin | None:
        """The local NED origin (HOME_POSITION), once the first GPS fixes are averaged."""
        return self._origin

    @property
    def ready(self) -> bool:
        """Attitude converged, origin set, and GPS seen within ``pos_valid_timeout_s``."""
        if not (self._att_converged and self._origin is not None and self._t_usec is not None):
            return False
        last = self._last_gps_usec
        return last is not None and (self._t_usec - last) * 1e-6 <= self.config.pos_valid_timeout_s

    @property
    def gyro_bias_B_rad_s(self) -> tuple[float, float, float]:
        return self.attitude.gyro_bias_B_rad_s

    def on_truth(self, truth: GroundTruth) -> None:
        """Ground truth is not used by this estimator."""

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
            return
        att = self.attitude
        c = self.config
        source = att.tilt_source
        if source != TILT_GRAVITY:
            gap_s = (t - self._last_gps_usec) * 1e-6
            if source == TILT_GPS and gap_s > c.gps_aid_max_gap_s:
                att.set_tilt_source(TILT_NONE)
            elif source == TILT_NONE and gap_s > c.att_gps_coast_s:
                att.set_tilt_source(TILT_GRAVITY)
        fx, fy, fz = att.update(dt, s.gyro_B_rad_s, s.accel_B_m_s2)
        if s.mag_fresh:
            att.correct_heading(s.mag_B_gauss)
        if not self._att_converged:
            self._track_convergence(dt)
        if self._origin is None:
            if s.baro_fresh and self._origin_n > 0:
                self._baro_sum += pressure_altitude_m(s.abs_pressure_hpa)
                self._baro_n += 1
            return
        ax, ay, az = self.axes
        ax.predict(fx, dt)
        ay.predict(fy, dt)
        az.predict(fz + c.gravity_m_s2, dt)
        dv = self._dv_W
        dv[0] += fx * dt
        dv[1] += fy * dt
        dv[2] += fz * dt
        self._dv_T += dt
        if s.baro_fresh:
            h = pressure_altitude_m(s.abs_pressure_hpa)
            if self._baro_ref_m is None:
                self._baro_ref_m = h + az.p
            self._fuse(_BARO, az, self._baro_ref_m - h, c.baro_sigma_m, True)

    def on_gps(self, g: GpsSample) -> None:
        c = self.config
        if g.fix_type < c.gps_min_fix_type or self._t_usec is None or g.time_usec == self._gps_msg_usec:
            return                     # no 3-D fix, no clock yet, or a repeated message
        self._gps_msg_usec = g.time_usec
        if self._origin is None:
            self._collect_origin(g)
            return
        n, e, d = self._origin.to_ned(g.lat_deg, g.lon_deg, g.alt_msl_m)
        vn, ve, vd = g.vel_N_m_s
        ax, ay, az = self.axes
        self._fuse(_GPS_N, ax, n, c.gps_pos_h_sigma_m, True)
        self._fuse(_GPS_E, ay, e, c.gps_pos_h_sigma_m, True)
        # With a baro the baro owns the altitude: a jumping GPS altitude is only rejected.
        self._fuse(_GPS_D, az, d, c.gps_pos_v_sigma_m, self._baro_ref_m is None)
        self._fuse(_GPS_VN, ax, vn, c.gps_vel_sigma_m_s, True)
        self._fuse(_GPS_VE, ay, ve, c.gps_vel_sigma_m_s, True)
        self._fuse(_GPS_VD, az, vd, c.gps_vel_sigma_m_s, True)
        prev_vel, prev_t = self._last_gps_vel, self._last_gps_usec
        if (self._att_init and prev_vel is not None and self._dv_T > 0.0
                and (self._t_usec - prev_t) * 1e-6 <= c.gps_aid_max_gap_s):
            # Specific force integrated over the GPS interval vs. dv_gps - g dT (attitude.py).
            r_W = (vn - prev_vel[0], ve - prev_vel[1], vd - prev_vel[2] - c.gravity_m_s2 * self._dv_T)
            if self.attitude.tilt_source != TILT_GPS:
                self.attitude.set_tilt_source(TILT_GPS)
            self.attitude.correct_tilt_by_velocity(tuple(self._dv_W), r_W)
        self._last_gps_vel = (vn, ve, vd)
        self._last_gps_usec = self._t_usec
        self._dv_W = [0.0, 0.0, 0.0]
        self._dv_T = 0.0
        self._est = None

    def estimate(self) -> StateEstimate | None:
        """None until the attitude is initialised; ``valid`` is ``ready``."""
        if not self._att_init:
            return None
        if self._est is None:
            att = self.attitude
            euler = euler_from_quat(att.q_WB)
            ax, ay, az = self.axes
            self._est = StateEstimate(
                time_usec=self._t_usec,
                p_W_m=(ax.p, ay.p, az.p),
                v_W_m_s=(ax.v, ay.v, az.v),
                q_WB=att.q_WB,
                euler_rad=euler,
                euler_rate_rad_s=euler_rates_from_body_rates(euler, att.omega_B_rad_s),
                omega_B_rad_s=att.omega_B_rad_s,
                valid=self.ready,
            )
        return self._est

    def _fuse(self, channel: int, axis: AxisFilter, z: float, sigma: float, may_reset: bool) -> None:
        c = self.config
        velocity = channel >= _GPS_VN
        if axis.update(z, sigma, velocity, c.innov_gate_sigma):
            self._rejects[channel] = 0
            return
        self._rejects[channel] += 1
        if may_reset and self._rejects[channel] >= c.gate_reset_count:
            # The filter has lost this axis (e.g. a long dropout): restart it at the measurement.
            self._rejects[channel] = 0
            sp, sv, sb = axis.std()
            if velocity:
                axis.reset(axis.p, z, axis.b, sp, c.init_vel_sigma_m_s, sb)
            else:
                axis.reset(z, axis.v, axis.b, c.init_pos_sigma_m, sv, sb)

    def _accumulate_init(self, s: SensorSample, dt: float) -> None:
        a = self._alignment.add(s, dt, self.config)
        if a is None:
            return
        self.attitude.reset(a.q_WB, a.gyro_bias_B_rad_s or (0.0, 0.0, 0.0))
        self._att_init = True

    def _track_convergence(self, dt: float) -> None:
        att = self.attitude
        ex, ey = att.tilt_err_W
        err = math.sqrt(ex * ex + ey * ey + att.yaw_err_rad * att.yaw_err_rad)
        a = min(1.0, dt / _CONV_TAU_S)
        self._conv_err = err if math.isinf(self._conv_err) else self._conv_err + a * (err - self._conv_err)
        if self._conv_err < math.radians(self.config.att_converged_deg):
            self._att_converged = True

    def _collect_origin(self, g: GpsSample) -> None:
        sums = self._origin_sums
        sums[0] += g.lat_deg
        sums[1] += g.lon_deg
        sums[2] += g.alt_msl_m
        self._origin_n += 1
        if self._origin_n < self.config.origin_fixes:
            return
        n = self._origin_n
        self._origin = GeoOrigin(sums[0] / n, sums[1] / n, sums[2] / n)
        c = self.config
        if self._baro_n:
            self._baro_ref_m = self._baro_sum / self._baro_n
        # The vehicle sat still at home while the fixes were averaged, so it is at the
        # origin, known as well as the mean of n fixes is.
        root_n = math.sqrt(n)
        sigmas = (c.gps_pos_h_sigma_m / root_n, c.gps_pos_h_sigma_m / root_n,
                  c.gps_pos_v_sigma_m / root_n)
        for axis, sigma_p, v in zip(self.axes, sigmas, g.vel_N_m_s):
            axis.reset(0.0, v, 0.0, sigma_p, c.init_vel_sigma_m_s, c.init_accel_bias_sigma_m_s2)
        self._last_gps_usec = self._t_usec
        self._last_gps_vel = tuple(g.vel_N_m_s)
        self._dv_W = [0.0, 0.0, 0.0]
        self._dv_T = 0.0
