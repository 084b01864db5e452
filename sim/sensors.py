"""Sensor models: IMU, magnetometer, barometer and GPS readings from the true state.

Owns: turning a PlantTruth into what HIL_SENSOR and HIL_GPS carry, with white
noise and constant biases from one seeded numpy Generator (same seed -> same
readings), each group at its own rate. Readings are immutable NamedTuples
(cheaper than frozen dataclasses at 250 Hz), in the units of the MAVLink
fields they feed:
- accel: specific force in FRD, m/s^2 (a - g, rotated into the body; -g on z_B
  at rest); gyro: omega_B, rad/s. Every call (the IMU runs at the HIL rate).
  No clipping or quantisation (PX4 quantises its id-0 IMU; we do not).
- mag: the configured Earth field (NED, gauss) rotated into the body (~100 Hz).
- baro: ISA pressure (hPa) at the altitude MSL, the pressure altitude it implies
  (m) and the ISA temperature (degC) (~50 Hz).
- GPS: lat/lon degE7 around the home, alt mm MSL, velocities cm/s, course cdeg
  (65535 = unknown, below 0.2 m/s ground speed), eph/epv = the configured
  1-sigma position noise in cm (PX4 reads them as cm; at least 1 cm), 3D fix.
A group is "fresh" when sim time has reached its next sample time; between
samples the last value is repeated and the HIL_SENSOR fields_updated bits are
cleared for it. With noise off there is neither noise nor bias.
Sensor faults (``set_fault(unit, kind)``; units gps, mag, baro, accel, gyro; kinds
with the values of MAVLink's FAILURE_TYPE, so the link passes them through):
OFF - no new samples (no HIL_GPS; mag/baro never fresh); STUCK - the last good
reading repeated (with new times); GARBAGE - uniform random values (GPS +-500 m,
mag +-1 G, baro +-50 hPa, accel +-50 m/s^2, gyro +-20 rad/s) from a generator
seeded off the run's own at the first garbage sample; WRONG - a plausible but
wrong value: GPS moved ``gps_glitch_m`` north plus ``gps_drift_m_s`` times the
time since the fault began (a jump or a drift), mag plus ``mag_disturbance_gauss``
along body y (interference), baro reading ``baro_offset_m`` higher. OFF and WRONG
are not modelled for the IMU (``SUPPORTED``).

Frames: NED world, FRD body. Time: integer microseconds of sim time.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from mqshared.geo import GeoOrigin
from mqshared.rotations import rotate_world_to_body
from sim.config import Home, SensorsConfig
from sim.physics.plant import PlantTruth

Vec3 = tuple[float, float, float]

# ISA troposphere (ICAO Doc 7488): p = P0 (1 - L h / T0)^(g M / (R L))
_P0_HPA = 1013.25
_T0_K = 288.15
_LAPSE_K_M = 0.0065
_EXPONENT = 5.25588
_COG_MIN_SPEED_M_S = 0.2
_NORMALS_BLOCK = 4096

# Sensor fault kinds: the values of MAVLink's FAILURE_TYPE (common.xml).
FAULT_OK, FAULT_OFF, FAULT_STUCK, FAULT_GARBAGE, FAULT_WRONG = 0, 1, 2, 3, 4
FAULT_NAMES = ("ok", "off", "stuck", "garbage", "wrong")
SENSOR_UNITS = ("gps", "mag", "baro", "accel", "gyro")
_ALL = frozenset(range(5))
SUPPORTED = {"gps": _ALL, "mag": _ALL, "baro": _ALL,
             "accel": frozenset({FAULT_OK, FAULT_STUCK, FAULT_GARBAGE}),
             "gyro": frozenset({FAULT_OK, FAULT_STUCK, FAULT_GARBAGE})}
_GARBAGE_SPAN = {"gps": 500.0, "mag": 1.0, "baro": 50.0, "accel": 50.0, "gyro": 20.0}


def isa_pressure_hpa(alt_msl_m: float) -> float:
    return _P0_HPA * (1.0 - _LAPSE_K_M * alt_msl_m / _T0_K) ** _EXPONENT


def isa_altitude_m(pressure_hpa: float) -> float:
    return _T0_K / _LAPSE_K_M * (1.0 - (pressure_hpa / _P0_HPA) ** (1.0 / _EXPONENT))


def isa_temperature_degc(alt_msl_m: float) -> float:
    return _T0_K - _LAPSE_K_M * alt_msl_m - 273.15


class SensorReading(NamedTuple):
    """One HIL_SENSOR's worth of data."""

    time_usec: int
    accel_B_m_s2: Vec3
    gyro_B_rad_s: Vec3
    mag_B_gauss: Vec3
    abs_pressure_hpa: float
    pressure_alt_m: float
    temperature_degc: float
    mag_fresh: bool
    baro_fresh: bool


class GpsReading(NamedTuple):
    """One HIL_GPS, in its wire units."""

    time_usec: int
    lat_e7: int
    lon_e7: int
    alt_mm: int
    eph_cm: int
    epv_cm: int
    vel_cm_s: int
    vn_cm_s: int
    ve_cm_s: int
    vd_cm_s: int
    cog_cdeg: int
    satellites_visible: int


class SensorSuite:
    """All sensors of the vehicle; call ``sample`` once per HIL period."""

    def __init__(self, config: SensorsConfig, home: Home, rng: np.random.Generator, noise: bool = True):
        self.config = config
        self.origin = GeoOrigin(home.lat_deg, home.lon_deg, home.alt_m)
        self.noise = noise
        self._rng = rng
        self._field_W = tuple(config.mag.field_ned_gauss)
        c = config
        if noise:
            # Draw order is fixed (accel, gyro, mag, baro biases, then noise
            # blocks) so one seed always gives the same readings.
            self.accel_bias = _bias(rng, c.accel.bias_m_s2, c.accel.bias_range_m_s2)
            self.gyro_bias = _bias(rng, c.gyro.bias_rad_s, c.gyro.bias_range_rad_s)
            self.mag_bias = _bias(rng, c.mag.bias_gauss, c.mag.bias_range_gauss)
            self.baro_bias = (c.baro.bias_hpa if c.baro.bias_hpa is not None
                              else float(rng.uniform(-c.baro.bias_range_hpa, c.baro.bias_range_hpa)))
            self._sigma = (c.accel.noise_m_s2, c.gyro.noise_rad_s, c.mag.noise_gauss, c.baro.noise_hpa,
                           c.gps.noise_horizontal_m, c.gps.noise_vertical_m, c.gps.noise_velocity_m_s)
        else:
            self.accel_bias = self.gyro_bias = self.mag_bias = (0.0, 0.0, 0.0)
            self.baro_bias = 0.0
            self._sigma = (0.0,) * 7
        self._normals: list[float] = []
        self._k = 0
        self._periods = (1e6 / c.mag.rate_hz, 1e6 / c.baro.rate_hz, 1e6 / c.gps.rate_hz)
        self._next = [0.0, 0.0, 0.0]           # next mag, baro, gps sample time (usec)
        self._mag = (0.0, 0.0, 0.0)
        self._baro = (0.0, 0.0, 0.0)
        # Sensor faults: unit -> (kind, start usec); STUCK values; the last readings sent.
        self._faults: dict[str, tuple[int, int]] = {}
        self._stuck: dict[str, tuple] = {}
        self._garbage_rng: np.random.Generator | None = None
        self._last_r: SensorReading | None = None
        self._last_gps: GpsReading | None = None
        self.gps_glitch_m = 10.0
        self.gps_drift_m_s = 0.0
        self.mag_disturbance_gauss = 0.15
        self.baro_offset_m = 5.0

    def _gauss(self, n: int) -> list[float]:
        """n standard normals (zeros when noise is off)."""
        if not self.noise:
            return [0.0] * n
        k = self._k
        if k + n > len(self._normals):
            self._normals = self._rng.standard_normal(_NORMALS_BLOCK).tolist()
            k = 0
        self._k = k + n
        return self._normals[k:k + n]

    def set_fault(self, unit: str, kind: int, time_usec: int) -> None:
        """Start (or with FAULT_OK end) a fault of ``unit``; ValueError if not modelled."""
        if kind not in SUPPORTED[unit]:
            raise ValueError(f"{unit} {FAULT_NAMES[kind]} is not simulated")
        faults = self._faults
        faults.pop(unit, None)
        self._stuck.pop(unit, None)
        if kind != FAULT_OK:
            faults[unit] = (kind, time_usec)

    def fault(self, unit: str) -> int:
        return self._faults.get(unit, (FAULT_OK, 0))[0]

    def sample(self, truth: PlantTruth, time_usec: int) -> tuple[SensorReading, GpsReading | None]:
        """The readings at ``time_usec``; the GPS reading only when one is due."""
        reading, gps = self._sample(truth, time_usec)
        if self._faults:
            reading, gps = self._apply_faults(reading, gps, time_usec)
        self._last_r = reading
        if gps is not None:
            self._last_gps = gps
        return reading, gps

    def _garbage(self, unit: str, n: int) -> list[float]:
        if self._garbage_rng is None:
            self._garbage_rng = np.random.default_rng(int(self._rng.integers(2**63)))
        span = _GARBAGE_SPAN[unit]
        return self._garbage_rng.uniform(-span, span, n).tolist()

    def _apply_faults(self, r: SensorReading, gps: GpsReading | None, time_usec: int):
        """The readings as the faulty sensors report them (see the module docstring)."""
        last_r = self._last_r if self._last_r is not None else r
        stuck = self._stuck
        for unit, (kind, t0_usec) in self._faults.items():
            if kind == FAULT_STUCK and unit not in stuck:
                stuck[unit] = (last_r, self._last_gps)       # the last reading before the fault
            held_r, held_gps = stuck.get(unit, (last_r, self._last_gps))
            if unit == "accel":
                r = r._replace(accel_B_m_s2=held_r.accel_B_m_s2 if kind == FAULT_STUCK
                               else tuple(self._garbage(unit, 3)))
            elif unit == "gyro":
                r = r._replace(gyro_B_rad_s=held_r.gyro_B_rad_s if kind == FAULT_STUCK
                               else tuple(self._garbage(unit, 3)))
            elif unit == "mag":
                r = self._mag_fault(r, kind, held_r)
            elif unit == "baro":
                r = self._baro_fault(r, kind, held_r)
            elif gps is not None:
                gps = self._gps_fault(gps, kind, held_gps, (time_usec - t0_usec) * 1e-6)
        return r, gps

    def _mag_fault(self, r: SensorReading, kind: int, held: SensorReading) -> SensorReading:
        if kind == FAULT_OFF:
            return r._replace(mag_B_gauss=held.mag_B_gauss, mag_fresh=False)
        if kind == FAULT_STUCK:
            return r._replace(mag_B_gauss=held.mag_B_gauss)
        if not r.mag_fresh:
            return r._replace(mag_B_gauss=held.mag_B_gauss)         # the last value repeated
        if kind == FAULT_GARBAGE:
            return r._replace(mag_B_gauss=tuple(self._garbage("mag", 3)))
        mx, my, mz = r.mag_B_gauss
        return r._replace(mag_B_gauss=(mx, my + self.mag_disturbance_gauss, mz))

    def _baro_fault(self, r: SensorReading, kind: int, held: SensorReading) -> SensorReading:
        if kind in (FAULT_OFF, FAULT_STUCK):
            return r._replace(abs_pressure_hpa=held.abs_pressure_hpa, pressure_alt_m=held.pressure_alt_m,
                              temperature_degc=held.temperature_degc,
                              baro_fresh=r.baro_fresh and kind == FAULT_STUCK)
        if not r.baro_fresh:
            return r._replace(abs_pressure_hpa=held.abs_pressure_hpa, pressure_alt_m=held.pressure_alt_m)
        p_hpa = (r.abs_pressure_hpa + self._garbage("baro", 1)[0] if kind == FAULT_GARBAGE
                 else isa_pressure_hpa(r.pressure_alt_m + self.baro_offset_m))
        return r._replace(abs_pressure_hpa=p_hpa, pressure_alt_m=isa_altitude_m(p_hpa))

    def _gps_fault(self, g: GpsReading, kind: int, held: GpsReading | None, age_s: float):
        if kind == FAULT_OFF:
            return None
        if kind == FAULT_STUCK:
            return held._replace(time_usec=g.time_usec) if held is not None else None
        n, e, d = self.origin.to_ned(g.lat_e7 * 1e-7, g.lon_e7 * 1e-7, g.alt_mm * 1e-3)
        if kind == FAULT_GARBAGE:
            dn, de, dd = self._garbage("gps", 3)
        else:
            dn, de, dd = self.gps_glitch_m + self.gps_drift_m_s * age_s, 0.0, 0.0
        lat, lon, alt = self.origin.to_geodetic(n + dn, e + de, d + dd)
        return g._replace(lat_e7=round(lat * 1e7), lon_e7=round(lon * 1e7), alt_mm=round(alt * 1000.0))

    def _sample(self, truth: PlantTruth, time_usec: int) -> tuple[SensorReading, GpsReading | None]:
        sa, sg, sm, sb, sh, sv, sw = self._sigma
        n0, n1, n2, n3, n4, n5 = self._gauss(6)
        f, w = truth.specific_force_B_m_s2, truth.omega_B_rad_s
        ba, bg = self.accel_bias, self.gyro_bias
        accel = (f[0] + ba[0] + sa * n0, f[1] + ba[1] + sa * n1, f[2] + ba[2] + sa * n2)
        gyro = (w[0] + bg[0] + sg * n3, w[1] + bg[1] + sg * n4, w[2] + bg[2] + sg * n5)
        nxt, periods = self._next, self._periods
        mag_fresh = time_usec >= nxt[0]
        if mag_fresh:
            nxt[0] += periods[0]
            m = rotate_world_to_body(truth.q_WB, self._field_W)
            bm = self.mag_bias
            e0, e1, e2 = self._gauss(3)
            self._mag = (m[0] + bm[0] + sm * e0, m[1] + bm[1] + sm * e1, m[2] + bm[2] + sm * e2)
        baro_fresh = time_usec >= nxt[1]
        if baro_fresh:
            nxt[1] += periods[1]
            alt = self.origin.alt_m - truth.p_W_m[2]
            p_hpa = isa_pressure_hpa(alt) + self.baro_bias + sb * self._gauss(1)[0]
            self._baro = (p_hpa, isa_altitude_m(p_hpa), isa_temperature_degc(alt))
        gps = None
        if time_usec >= nxt[2]:
            nxt[2] += periods[2]
            gps = self._gps(truth, time_usec, sh, sv, sw)
        p_hpa, p_alt, temp = self._baro
        return (SensorReading(time_usec, accel, gyro, self._mag, p_hpa, p_alt, temp, mag_fresh, baro_fresh),
                gps)

    def _gps(self, truth: PlantTruth, time_usec: int, sh: float, sv: float, sw: float) -> GpsReading:
        g = self._gauss(6)
        p, v = truth.p_W_m, truth.v_W_m_s
        lat, lon, alt = self.origin.to_geodetic(p[0] + sh * g[0], p[1] + sh * g[1], p[2] + sv * g[2])
        vn, ve, vd = v[0] + sw * g[3], v[1] + sw * g[4], v[2] + sw * g[5]
        speed = math.hypot(vn, ve)
        cog = (round(math.degrees(math.atan2(ve, vn)) * 100.0) % 36000
               if speed >= _COG_MIN_SPEED_M_S else 65535)
        return GpsReading(
            time_usec, round(lat * 1e7), round(lon * 1e7), round(alt * 1000.0),
            max(1, round(sh * 100.0)), max(1, round(sv * 100.0)),
            min(65535, round(speed * 100.0)), _cm(vn), _cm(ve), _cm(vd), cog,
            self.config.gps.satellites_visible,
        )

    def truth_geodetic(self, truth: PlantTruth) -> tuple[int, int, int]:
        """(lat degE7, lon degE7, alt mm MSL) of the true position, for HIL_STATE_QUATERNION."""
        lat, lon, alt = self.origin.to_geodetic(*truth.p_W_m)
        return round(lat * 1e7), round(lon * 1e7), round(alt * 1000.0)


def _bias(rng: np.random.Generator, fixed, bias_range: float) -> Vec3:
    if fixed is not None:
        return tuple(float(b) for b in fixed)
    return tuple(rng.uniform(-bias_range, bias_range, 3).tolist())


def _cm(v_m_s: float) -> int:
    """m/s -> cm/s clipped to int16 (HIL_GPS vn/ve/vd)."""
    return max(-32768, min(32767, round(v_m_s * 100.0)))
