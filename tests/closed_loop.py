"""In-process closed loop for the control tests: plant truth -> controller -> allocator -> plant.

Owns: flying one controller against the simulator's plant without any link:
truth is turned into a StateEstimate (Euler angles from q_WB, Euler rates from
omega_B, as an ideal estimator would), the controller runs at ``ctrl_hz``
(250 Hz, PX4 SITL's rate) and the physics at 1 kHz, faults are injected into
the PLANT only (the controller never sees them), and the flight is recorded.
Also the paper's Task 1 reference (DESIGN 6) and IAE per axis.

The plant flies configs/airframes/modified_quadrotor.yaml (truth); the
controller and allocator get configs/autopilot/nominal_airframe.yaml.
Not a test module itself (no test_ prefix); tests and bench/ import it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from autopilot.allocation import Allocator, AllocatorConfig
from autopilot.control import make_controller
from autopilot.settings import load_gains
from autopilot.topics import GpsSample, Reference, SensorSample, StateEstimate, Wrench
from mqshared.airframe import load_airframe
from mqshared.metrics import integrate_abs, wrap_angle
from mqshared.names import AXES, TASK1_FAULTS  # noqa: F401  (bench/ and tests take them from here too)
from mqshared.rotations import euler_from_quat, euler_rates_from_body_rates
from sim.physics.models import make_plant

ROOT = Path(__file__).resolve().parents[1]
PLANT_AIRFRAME = ROOT / "configs" / "airframes" / "modified_quadrotor.yaml"
NOMINAL_AIRFRAME = ROOT / "configs" / "autopilot" / "nominal_airframe.yaml"


def _ramp(t: float, t0: float, t1: float, a: float, b: float):
    """Value and rate of a linear move a -> b over [t0, t1], held outside it."""
    if t <= t0:
        return a, 0.0
    if t >= t1:
        return b, 0.0
    return a + (b - a) * (t - t0) / (t1 - t0), (b - a) / (t1 - t0)


def task1_reference(t_s: float, yaw_rad: float = 0.2) -> Reference:
    """DESIGN 6 Task 1: climb to 3 m in 0-5 s, then the 4 m x 3 m rectangle, hold to 30 s.

    Piecewise linear, so the acceleration is zero except at the corners (impulses,
    not representable: a_W_m_s2 = 0).
    """
    x, vx = _ramp(t_s, 5.0, 10.0, 0.0, 4.0)
    if t_s > 15.0:
        x, vx = _ramp(t_s, 15.0, 20.0, 4.0, 0.0)
    y, vy = _ramp(t_s, 10.0, 15.0, 0.0, 3.0)
    if t_s > 20.0:
        y, vy = _ramp(t_s, 20.0, 25.0, 3.0, 0.0)
    z, vz = _ramp(t_s, 0.0, 5.0, 0.0, -3.0)
    return Reference(int(t_s * 1e6), (x, y, z), (vx, vy, vz), (0.0, 0.0, 0.0), yaw_rad)


def hold_reference(p_W_m=(0.0, 0.0, -3.0), yaw_rad: float = 0.0):
    """A constant setpoint (a step when it differs from the start)."""
    def ref(t_s: float) -> Reference:
        return Reference(int(t_s * 1e6), tuple(p_W_m), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), yaw_rad)
    return ref


@dataclass
class Flight:
    """One recorded flight, sampled at the control rate."""

    t: np.ndarray            # (n,) s
    p: np.ndarray            # (n, 3) m, NED
    euler: np.ndarray        # (n, 3) rad
    ref_p: np.ndarray        # (n, 3)
    ref_yaw: np.ndarray      # (n,)
    w: np.ndarray            # (n, 6) rotor speeds, rad/s (truth)
    wrench: np.ndarray       # (n, 4) commanded U1..U4
    crashed: bool
    crash_reason: str
    on_ground_end: bool

    def error(self, axis: str) -> np.ndarray:
        """Tracking error per axis: x, y, z vs the reference; phi, theta vs 0 (Eq. 27); psi vs ref."""
        i = AXES.index(axis)
        if i < 3:
            return self.p[:, i] - self.ref_p[:, i]
        if axis == "psi":
            return wrap_angle(self.euler[:, 2] - self.ref_yaw)
        return self.euler[:, i - 3]

    def iae(self, t0: float = 0.0, t1: float = math.inf) -> dict[str, float]:
        """Integral of |error| over [t0, t1] per axis (mqshared/metrics.py, on the control grid)."""
        return {a: integrate_abs(self.t, self.error(a), t0, t1)[0] for a in AXES}

    def max_abs_error(self, axis: str, t0: float = 0.0, t1: float = math.inf) -> float:
        sel = (self.t >= t0) & (self.t <= t1)
        return float(np.max(np.abs(self.error(axis)[sel])))


def estimate_from_truth(tr) -> StateEstimate:
    euler = euler_from_quat(tr.q_WB)
    rates = euler_rates_from_body_rates(euler, tr.omega_B_rad_s)
    return StateEstimate(int(round(tr.time_s * 1e6)), tr.p_W_m, tr.v_W_m_s, tr.q_WB, euler,
                         rates, tr.omega_B_rad_s)


def fly(controller: str = "at2fbc", reference=task1_reference, t_end_s: float = 30.0,
        model: str = "rigid", faults=(), start_p_W_m=(0.0, 0.0, 0.0), start_yaw_rad: float = 0.0,
        gains=None, ctrl_hz: float = 250.0, physics_dt_s: float = 0.001,
        allocator_config: AllocatorConfig | None = None, estimate=estimate_from_truth,
        fault_model: str = "rotor", plant_changes=(), on_step=None) -> Flight:
    """Fly ``controller`` (a name) from rest at ``start_p_W_m`` (airborne, trimmed, iff z < 0);
    ``estimate(truth) -> StateEstimate`` is what the controller sees (default: exact truth).
    ``plant_changes``: (t_s, mass_scale, inertia_scale) events on the plant. ``on_step(t_s,
    truth, allocation)``, when given, is called each control step after the allocation (an
    observer such as the FDI layer: it gets the truth's IMU quantities and the commands)."""
    nominal = load_airframe(NOMINAL_AIRFRAME)
    ctl = make_controller(controller, nominal, gains if gains is not None else load_gains(controller))
    alloc = Allocator(nominal, allocator_config)
    plant = make_plant(model, load_airframe(PLANT_AIRFRAME), dt_s=physics_dt_s, fault_model=fault_model)
    airborne = start_p_W_m[2] < 0.0
    weight = nominal.mass_kg * nominal.gravity_m_s2
    trim = alloc.allocate(Wrench(weight, 0.0, 0.0, 0.0)).w_cmd_rad_s if airborne else (0.0,) * 6
    plant.reset(p_W_m=tuple(start_p_W_m), yaw_rad=start_yaw_rad, rotor_speed_rad_s=trim)
    sub = int(round(1.0 / (ctrl_hz * physics_dt_s)))
    dt = sub * physics_dt_s
    n = int(round(t_end_s / dt))
    pending = sorted(faults)
    changes = sorted(plant_changes)
    rec = {k: [] for k in ("t", "p", "e", "rp", "ry", "w", "u")}
    for k in range(n + 1):
        t = k * dt
        while pending and pending[0][0] <= t + 1e-9:
            _, motor, beta = pending.pop(0)
            plant.set_loss(motor, beta)
        while changes and changes[0][0] <= t + 1e-9:
            _, mass_scale, inertia_scale = changes.pop(0)
            plant.set_mass_inertia_scale(mass_scale, inertia_scale)
        tr = plant.truth()
        est = estimate(tr)
        ref = reference(t)
        u = ctl.update(t, dt, est, ref)
        allocation = alloc.allocate(u)
        cmd = allocation.w_cmd_rad_s
        if on_step is not None:
            on_step(t, tr, allocation)
        rec["t"].append(t)
        rec["p"].append(tr.p_W_m)
        rec["e"].append(est.euler_rad)
        rec["rp"].append(ref.p_W_m)
        rec["ry"].append(ref.yaw_rad)
        rec["w"].append(tr.rotor_speed_rad_s)
        rec["u"].append((u.thrust_n, u.roll_nm, u.pitch_nm, u.yaw_nm))
        if k == n or plant.crashed:
            break
        for _ in range(sub):
            plant.step(cmd)
    a = {k: np.asarray(v, dtype=float) for k, v in rec.items()}
    return Flight(a["t"], a["p"], a["e"], a["rp"], a["ry"], a["w"], a["u"],
                  plant.crashed, plant.crash_reason, plant.on_ground)


@dataclass(frozen=True)
class StepMetrics:
    overshoot: float        # fraction of the step beyond the target (0.1 = 10 %)
    settle_s: float         # last time outside +-band of the step, from the step time
    final_error: float      # |error| at the end, in step units (m or rad)


def step_metrics(flight: Flight, axis: str, step: float, band: float = 0.05) -> StepMetrics:
    """Overshoot and settling of a step of size ``step`` applied at t = 0 on ``axis``."""
    e = flight.error(axis)                      # actual - target
    progress = (e + step) / step                # 0 at start, 1 at target
    over = max(0.0, float(np.max(progress)) - 1.0)
    outside = np.nonzero(np.abs(e) > band * abs(step))[0]
    settle = float(flight.t[outside[-1]]) if outside.size else 0.0
    return StepMetrics(over, settle, float(abs(e[-1])))


def fly_step(controller: str, axis: str, step: float, t_end_s: float = 12.0, **kw) -> Flight:
    """From a trimmed hover at 3 m, yaw 0: a step of ``step`` in x, y, z (m) or psi (rad) at t = 0."""
    start = (0.0, 0.0, -3.0)
    target = list(start)
    yaw = 0.0
    if axis == "psi":
        yaw = step
    else:
        target["xyz".index(axis)] += step
    return fly(controller, hold_reference(tuple(target), yaw), t_end_s, start_p_W_m=start, **kw)


def feed_sensors(est, usec: int, sample, fix) -> None:
    """Hand the sim's sensor models' output (sim/sensors.py: a sample, and a GPS fix or None) to an
    autopilot estimator as the vehicle's topics, in the units the HIL link carries."""
    est.on_sensor(SensorSample(usec, sample.accel_B_m_s2, sample.gyro_B_rad_s, sample.mag_B_gauss,
                               sample.abs_pressure_hpa, sample.pressure_alt_m, sample.temperature_degc,
                               True, sample.mag_fresh, sample.baro_fresh))
    if fix is not None:
        est.on_gps(GpsSample(usec, fix.lat_e7 * 1e-7, fix.lon_e7 * 1e-7, fix.alt_mm * 1e-3,
                             (fix.vn_cm_s * 1e-2, fix.ve_cm_s * 1e-2, fix.vd_cm_s * 1e-2),
                             fix.eph_cm * 1e-2, fix.epv_cm * 1e-2, 3, fix.satellites_visible))
