"""In-process closed loop for the spin-mode tests: the rigid plant on truth, AT2FBC until the switch, then the spin cascade.

Owns: flying a loss pattern through the switch to the relaxed-hover controller
(autopilot/control/spin.py + autopilot/allocation/spin.py) without any link: the
yaw-holding controller (AT2FBC and the nominal allocator, tests/closed_loop.py's
pieces) flies until ``t_switch_s``, the rotors are lost in the PLANT at ``t_loss_s``,
and from the switch on the spin controller flies with the loss pattern it is given
(in the vehicle that pattern is the FDI's estimate). The estimate is truth, or the
sim's sensor models through the autopilot's estimator (SensorEstimator).
Not a test module itself (no test_ prefix).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from autopilot.allocation import Allocator
from autopilot.allocation.spin import SpinAllocator
from autopilot.control import make_controller
from autopilot.control.spin import SpinController, SpinGains
from autopilot.estimation import make_estimator
from autopilot.settings import load_estimator_config, load_gains
from autopilot.topics import GroundTruth, Reference, Wrench
from mqshared.airframe import load_airframe
from mqshared.strict_yaml import load_file
from sim.config import load_sim_config
from sim.physics.models import make_plant
from sim.sensors import SensorSuite
from closed_loop import (NOMINAL_AIRFRAME, PLANT_AIRFRAME, ROOT, estimate_from_truth, feed_sensors,
                         hold_reference)

SPIN_GAINS = ROOT / "configs" / "controllers" / "spin.yaml"


@dataclass
class SpinFlight:
    t: np.ndarray          # (n,) s
    p: np.ndarray          # (n, 3) m NED
    ref_p: np.ndarray      # (n, 3)
    omega: np.ndarray      # (n, 3) rad/s body
    tilt_deg: np.ndarray   # (n,)
    w: np.ndarray          # (n, 6) rotor speeds (truth)
    att_err_deg: np.ndarray  # (n,) rotation angle between the estimated and the true q_WB
    pos_err_m: np.ndarray    # (n,) |estimated - true position| (estimator frame)
    axis_xy: np.ndarray      # (n, 2) north, east components of the true thrust axis z_B (down-pointing)
    axis_des_xy: np.ndarray  # (n, 2) the spin controller's n_des (NaN before the switch)
    crashed: bool
    crash_reason: str

    def horizontal_error(self) -> np.ndarray:
        return np.hypot(self.p[:, 0] - self.ref_p[:, 0], self.p[:, 1] - self.ref_p[:, 1])

    def window(self, t0: float, t1: float = np.inf) -> np.ndarray:
        return (self.t >= t0) & (self.t <= t1)


class SensorEstimator:
    """The sim's sensor models feeding the autopilot's estimator (``ekf`` or ``complementary``):
    ``(truth, time_usec) -> StateEstimate | None``, and where the sim's home (the true origin)
    is in the estimator's frame."""

    def __init__(self, name: str = "ekf", seed: int = 1):
        sim = load_sim_config(ROOT / "configs" / "sim" / "default.yaml")
        self._home = sim.home
        self._suite = SensorSuite(sim.sensors, sim.home, np.random.default_rng(seed))
        self._est = make_estimator(name, load_estimator_config(ROOT / "configs" / "autopilot" / "estimator.yaml"))

    def __call__(self, tr, usec: int):
        s, g = self._suite.sample(tr, usec)
        lat, lon, alt = self._suite.origin.to_geodetic(*tr.p_W_m)
        est = self._est
        est.on_truth(GroundTruth(usec, tr.q_WB, tr.omega_B_rad_s, lat, lon, alt, tr.v_W_m_s))
        feed_sensors(est, usec, s, g)
        return est.estimate()

    def home_offset(self):
        """The true origin (the sim's home) in the estimator's NED frame, m."""
        h = self._home
        return self._est.origin.to_ned(h.lat_deg, h.lon_deg, h.alt_m)


def climb_and_hold(t_s: float) -> Reference:
    """From the ground: up to 3 m in 5 s, then hold (yaw reference 0, ignored while spinning)."""
    u = min(1.0, max(0.0, t_s / 5.0))
    return Reference(round(t_s * 1e6), (0.0, 0.0, -3.0 * u), (0.0, 0.0, -0.6 if 0.0 < u < 1.0 else 0.0),
                     (0.0, 0.0, 0.0), 0.0)


def fly_spin(lost=(1, 3), t_loss_s: float = 2.0, t_switch_s: float = 2.3, t_end_s: float = 20.0,
             reference=None, gains: SpinGains | None = None, ctrl_hz: float = 250.0,
             sensors: SensorEstimator | None = None, wait_s: float = 3.0) -> SpinFlight:
    """Hover at 3 m, lose ``lost`` (motors 1..6) at t_loss_s, switch to the spin mode at t_switch_s.

    With ``sensors`` the controllers fly on that estimate: the vehicle starts on the ground,
    waits ``wait_s`` for the estimator, then climbs (climb_and_hold); times are from the end of
    the wait, and positions are the TRUE ones in the estimator's frame."""
    nominal = load_airframe(NOMINAL_AIRFRAME)
    reference = reference or (climb_and_hold if sensors else hold_reference((0.0, 0.0, -3.0)))
    gains = gains or load_file(SPIN_GAINS, SpinGains)
    k = tuple(0.0 if i + 1 in lost else 1.0 for i in range(6))
    ctl = make_controller("at2fbc", nominal, load_gains("at2fbc"))
    alloc = Allocator(nominal)
    spin_ctl = spin_alloc = None
    plant = make_plant("rigid", load_airframe(PLANT_AIRFRAME))
    weight = nominal.mass_kg * nominal.gravity_m_s2
    if sensors is None:
        plant.reset(p_W_m=(0.0, 0.0, -3.0),
                    rotor_speed_rad_s=alloc.allocate(Wrench(weight, 0.0, 0.0, 0.0)).w_cmd_rad_s)
        n_wait = 0
    else:
        plant.reset()
    sub = int(round(1.0 / (ctrl_hz * plant.dt_s)))
    dt = sub * plant.dt_s
    if sensors is not None:
        n_wait = int(round(wait_s / dt))
        for step in range(n_wait):
            sensors(plant.truth(), round(step * dt * 1e6))
            for _ in range(sub):
                plant.step((0.0,) * 6)
    rec = {key: [] for key in ("t", "p", "rp", "om", "tilt", "w", "att", "pos", "ax", "axd")}
    lost_done = False
    for step in range(int(round(t_end_s / dt)) + 1):
        t = step * dt
        if not lost_done and t >= t_loss_s - 1e-9:
            for m in lost:
                plant.set_loss(m, 1.0)
            lost_done = True
        tr = plant.truth()
        if sensors is None:
            est, p_true = estimate_from_truth(tr), tr.p_W_m
        else:
            est = sensors(tr, round((step + n_wait) * dt * 1e6))
            assert est is not None and est.valid, "the estimator is not ready after the wait"
            est = replace(est, time_usec=round(t * 1e6))
            p_true = tuple(a + b for a, b in zip(tr.p_W_m, sensors.home_offset()))
        ref = reference(t)
        if t >= t_switch_s - 1e-9:
            if spin_ctl is None:
                spin_alloc = SpinAllocator(nominal, k, "pitch" if 1 in lost or 3 in lost else "roll")
                spin_ctl = SpinController(nominal, gains, k, spin_alloc.torque_max_nm)
                spin_ctl.reset(est.omega_B_rad_s[2])
            cmd = spin_alloc.allocate(spin_ctl.update(t, dt, est, ref)).w_cmd_rad_s
        else:
            cmd = alloc.allocate(ctl.update(t, dt, est, ref)).w_cmd_rad_s
        qw, qx, qy, qz = tr.q_WB
        rec["t"].append(t)
        rec["p"].append(p_true)
        rec["rp"].append(ref.p_W_m)
        rec["om"].append(tr.omega_B_rad_s)
        rec["tilt"].append(np.degrees(np.arccos(min(1.0, 1.0 - 2.0 * (qx * qx + qy * qy)))))
        rec["w"].append(tr.rotor_speed_rad_s)
        dot = abs(sum(a * b for a, b in zip(est.q_WB, tr.q_WB)))
        rec["att"].append(np.degrees(2.0 * np.arccos(min(1.0, dot))))
        rec["pos"].append(float(np.linalg.norm(np.subtract(est.p_W_m, p_true))))
        rec["ax"].append((2.0 * (qx * qz + qw * qy), 2.0 * (qy * qz - qw * qx)))
        d = spin_ctl.diagnostics() if spin_ctl is not None else {}
        rec["axd"].append((d.get("n_des_x", np.nan), d.get("n_des_y", np.nan)))
        if plant.crashed:
            break
        for _ in range(sub):
            plant.step(cmd)
    a = {key: np.asarray(v, dtype=float) for key, v in rec.items()}
    return SpinFlight(a["t"], a["p"], a["rp"], a["om"], a["tilt"], a["w"], a["att"], a["pos"], a["ax"],
                      a["axd"], plant.crashed, plant.crash_reason)
