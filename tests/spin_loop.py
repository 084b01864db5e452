"""In-process closed loop for the spin-mode tests: the rigid plant on truth, AT2FBC until the switch, then the spin cascade.

Owns: flying a loss pattern through the switch to the relaxed-hover controller
(autopilot/control/spin.py + autopilot/allocation/spin.py) without any link: the
yaw-holding controller (AT2FBC and the nominal allocator, tests/closed_loop.py's
pieces) flies until ``t_switch_s``, the rotors are lost in the PLANT at ``t_loss_s``,
and from the switch on the spin controller flies with the loss pattern it is given
(in the vehicle that pattern is the FDI's estimate). Truth is the estimate.
Not a test module itself (no test_ prefix).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from autopilot.allocation import Allocator
from autopilot.allocation.spin import SpinAllocator
from autopilot.control import make_controller
from autopilot.control.spin import SpinController, SpinGains
from autopilot.settings import load_gains
from autopilot.topics import Wrench
from mqshared.airframe import load_airframe
from mqshared.strict_yaml import load_file
from sim.physics.plant import make_plant
from tests.closed_loop import NOMINAL_AIRFRAME, PLANT_AIRFRAME, ROOT, estimate_from_truth, hold_reference

SPIN_GAINS = ROOT / "configs" / "controllers" / "spin.yaml"


@dataclass
class SpinFlight:
    t: np.ndarray          # (n,) s
    p: np.ndarray          # (n, 3) m NED
    ref_p: np.ndarray      # (n, 3)
    omega: np.ndarray      # (n, 3) rad/s body
    tilt_deg: np.ndarray   # (n,)
    w: np.ndarray          # (n, 6) rotor speeds (truth)
    crashed: bool
    crash_reason: str

    def horizontal_error(self) -> np.ndarray:
        return np.hypot(self.p[:, 0] - self.ref_p[:, 0], self.p[:, 1] - self.ref_p[:, 1])

    def window(self, t0: float, t1: float = np.inf) -> np.ndarray:
        return (self.t >= t0) & (self.t <= t1)


def fly_spin(lost=(1, 3), t_loss_s: float = 2.0, t_switch_s: float = 2.3, t_end_s: float = 20.0,
             reference=None, gains: SpinGains | None = None, ctrl_hz: float = 250.0,
             estimate=estimate_from_truth) -> SpinFlight:
    """Hover at 3 m, lose ``lost`` (motors 1..6) at t_loss_s, switch to the spin mode at t_switch_s."""
    nominal = load_airframe(NOMINAL_AIRFRAME)
    reference = reference or hold_reference((0.0, 0.0, -3.0))
    gains = gains or load_file(SPIN_GAINS, SpinGains)
    k = tuple(0.0 if i + 1 in lost else 1.0 for i in range(6))
    ctl = make_controller("at2fbc", nominal, load_gains("at2fbc"))
    alloc = Allocator(nominal)
    spin_ctl = spin_alloc = None
    plant = make_plant("rigid", load_airframe(PLANT_AIRFRAME))
    weight = nominal.mass_kg * nominal.gravity_m_s2
    plant.reset(p_W_m=(0.0, 0.0, -3.0), rotor_speed_rad_s=alloc.allocate(Wrench(weight, 0.0, 0.0, 0.0)).w_cmd_rad_s)
    sub = int(round(1.0 / (ctrl_hz * plant.dt_s)))
    dt = sub * plant.dt_s
    rec = {key: [] for key in ("t", "p", "rp", "om", "tilt", "w")}
    lost_done = False
    for step in range(int(round(t_end_s / dt)) + 1):
        t = step * dt
        if not lost_done and t >= t_loss_s - 1e-9:
            for m in lost:
                plant.set_loss(m, 1.0)
            lost_done = True
        tr = plant.truth()
        est = estimate(tr)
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
        rec["p"].append(tr.p_W_m)
        rec["rp"].append(ref.p_W_m)
        rec["om"].append(tr.omega_B_rad_s)
        rec["tilt"].append(np.degrees(np.arccos(min(1.0, 1.0 - 2.0 * (qx * qx + qy * qy)))))
        rec["w"].append(tr.rotor_speed_rad_s)
        if plant.crashed:
            break
        for _ in range(sub):
            plant.step(cmd)
    a = {key: np.asarray(v, dtype=float) for key, v in rec.items()}
    return SpinFlight(a["t"], a["p"], a["rp"], a["om"], a["tilt"], a["w"], plant.crashed, plant.crash_reason)
