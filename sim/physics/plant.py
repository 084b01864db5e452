"""The plant: one modified quadrotor stepped at a fixed rate, with faults and a ground plane.

Owns: what both dynamic models share - time, the motors, the faults (beta_i of
Eq. (4)-(5)), mass/inertia scaling (Task 3), ground contact and crash detection.
The models (sim/physics/rigid.py, sim/physics/paper.py) subclass Plant and supply
the body dynamics and RK4; sim/physics/models.py picks one by name (make_plant),
so this module imports neither.

Motors: W_cmd is clamped to [0, W_max,i] (NaN -> 0) and W follows the first-order
lag dW/dt = (W_cmd - W)/tau. That ODE is linear and independent of the body, so
it is solved exactly: W(t) = W_cmd + D e^{-t/tau}. The body's RK4 then reads the
exact rotor speeds at its stage times t, t + h/2, t + h, which is classical RK4
for a non-autonomous ODE (4th order). Because U and h_z are linear in W^2 and W,
they are A + B E + C E^2 with E = e^{-t/tau}: three basis wrenches per command,
cheap to evaluate at every stage. The rotor spin-up reaction torque (JH dW/dt
about z_B) is not modelled, as in the paper: with its JH = 5e-4 kg m^2 and our
20 ms motor lag a 100 rad/s step of rotor 5 would give JH dW/dt = 2.5 N m, some
25 times the 0.095 N m of yaw torque the same step makes through Eq. (3).

Ground: the plane z_W = 0 (NED; airborne iff z < 0). Resting on it the vehicle
is level at its yaw, with v = omega = 0 (no sinking, sliding or spinning) until
the total thrust exceeds the weight. Touching down faster than crash_speed_m_s,
or tilting past 90 degrees at any time, is a crash: the plant freezes as a wreck
(position and attitude kept, v = omega = a = 0, rotors stopped) and reports why.

Frames: NED world, FRD body. Units: SI. Time: sim time, steps of dt_s.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from mqshared.airframe import N_ROTORS, SPIN_SIGN_PHYSICAL, Airframe
from sim.physics.rotors import RotorModel

@dataclass(slots=True)
class PlantTruth:
    """The true state at ``time_s`` (NED/FRD, SI). Never changed once built; not frozen
    because it is built every period and a frozen __init__ costs ~0.25 us a field."""

    time_s: float
    p_W_m: tuple[float, float, float]
    v_W_m_s: tuple[float, float, float]
    a_W_m_s2: tuple[float, float, float]
    q_WB: tuple[float, float, float, float]          # (w, x, y, z)
    euler_rad: tuple[float, float, float]            # (phi, theta, psi), ZYX
    omega_B_rad_s: tuple[float, float, float]
    specific_force_B_m_s2: tuple[float, float, float]
    rotor_speed_rad_s: tuple[float, ...]
    on_ground: bool
    crashed: bool
    crash_reason: str


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


class Plant:
    """Shared state and stepping; subclasses define the body dynamics."""

    spin_signs: tuple[float, ...]        # set by each model (see sim/physics/rotors.py)

    def __init__(self, airframe: Airframe, dt_s: float, crash_speed_m_s: float, fault_model: str = "rotor"):
        if not _finite(dt_s) or dt_s <= 0.0:
            raise ValueError(f"dt_s must be a positive number, got {dt_s!r}")
        if not _finite(crash_speed_m_s) or crash_speed_m_s <= 0.0:
            raise ValueError(f"crash_speed_m_s must be positive, got {crash_speed_m_s!r}")
        self.airframe = airframe
        self.dt_s = float(dt_s)
        self.crash_speed_m_s = float(crash_speed_m_s)
        if airframe.rotors.spin_sign != SPIN_SIGN_PHYSICAL:
            raise ValueError(f"airframe: spin_sign {list(airframe.rotors.spin_sign)} is not the physical "
                             f"{list(SPIN_SIGN_PHYSICAL)} (a rotor's reaction torque opposes its spin)")
        self._rotors = RotorModel(airframe, self.spin_signs, fault_model)
        self._frozen_w_sq = [0.0] * N_ROTORS
        tau = airframe.rotors.time_constant_s
        self._a_full = math.exp(-dt_s / tau) if tau > 0.0 else 0.0
        self._a_half = math.exp(-0.5 * dt_s / tau) if tau > 0.0 else 0.0
        self._w_max = tuple(airframe.rotors.speed_max_rad_s)
        self._g = airframe.gravity_m_s2
        self._mass_scale = 1.0
        self._inertia_scale = 1.0
        self._air = (0.0, 0.0, 0.0)
        self._air_quad = 0.0
        self._air_on = False
        self._update_constants()
        self.reset()

    # ---- public API -------------------------------------------------------
    @property
    def time_s(self) -> float:
        return self._steps * self.dt_s

    def reset(self, p_W_m=(0.0, 0.0, 0.0), yaw_rad=0.0, v_W_m_s=(0.0, 0.0, 0.0),
              rotor_speed_rad_s=(0.0,) * N_ROTORS, omega_B_rad_s=(0.0, 0.0, 0.0)) -> None:
        """Start again at time 0, level at ``yaw_rad``; airborne iff z < 0.

        On the ground the velocities are ignored (the vehicle rests).
        """
        values = [*p_W_m, yaw_rad, *v_W_m_s, *rotor_speed_rad_s, *omega_B_rad_s]
        if (len(p_W_m), len(v_W_m_s), len(omega_B_rad_s), len(rotor_speed_rad_s)) != (3, 3, 3, N_ROTORS):
            raise ValueError("reset: p_W_m, v_W_m_s, omega_B_rad_s need 3 values, rotor_speed_rad_s 6")
        if not all(_finite(v) for v in values):
            raise ValueError("reset: every value must be a finite number")
        if p_W_m[2] > 0.0:
            raise ValueError(f"reset: z = {p_W_m[2]} m is below the ground (NED, z <= 0)")
        self._steps = 0
        self.on_ground = p_W_m[2] >= 0.0
        self.crashed = False
        self.crash_reason = ""
        self._w_now = tuple(min(max(float(w), 0.0), m) for w, m in zip(rotor_speed_rad_s, self._w_max))
        self._raw_cmd = None
        self._basis = None
        zero = (0.0, 0.0, 0.0)
        self._reset_body(tuple(float(x) for x in p_W_m), float(yaw_rad),
                         zero if self.on_ground else tuple(float(v) for v in v_W_m_s),
                         zero if self.on_ground else tuple(float(w) for w in omega_B_rad_s))

    def set_loss(self, motor: int, beta: float) -> None:
        """beta_i of Eq. (4)-(5) for motor 1..6: 0 healthy, 1 total loss."""
        if isinstance(motor, bool) or not isinstance(motor, int) or not 1 <= motor <= N_ROTORS:
            raise ValueError(f"motor must be an integer 1..{N_ROTORS}, got {motor!r}")
        if not _finite(beta) or not 0.0 <= beta <= 1.0:
            raise ValueError(f"loss of motor {motor} must be in [0, 1], got {beta!r}")
        losses = list(self._rotors.losses)
        losses[motor - 1] = float(beta)
        self._frozen_w_sq[motor - 1] = self.rotor_speeds()[motor - 1] ** 2
        self._rebase_with(lambda: self._rotors.set_losses(losses, self._frozen_w_sq))

    def losses(self) -> tuple[float, ...]:
        return self._rotors.losses

    def set_mass_inertia_scale(self, mass_scale: float, inertia_scale: float) -> None:
        """Multiply the airframe's mass and inertia (Task 3's model uncertainty)."""
        for name, v in (("mass_scale", mass_scale), ("inertia_scale", inertia_scale)):
            if not _finite(v) or v <= 0.0:
                raise ValueError(f"{name} must be a positive number, got {v!r}")
        self._mass_scale, self._inertia_scale = float(mass_scale), float(inertia_scale)
        self._rebase_with(self._update_constants)

    def set_air(self, v_air_W_m_s=(0.0, 0.0, 0.0), quadratic_drag_kg_m: float | None = None) -> None:
        """The air velocity (NED, m/s; wind) the drag acts against from the next step on, and
        optionally the quadratic body drag c = rho C_d A / 2 (kg/m). Rigid model only."""
        air = tuple(float(v) for v in v_air_W_m_s)
        quad = self._air_quad if quadratic_drag_kg_m is None else quadratic_drag_kg_m
        if len(air) != 3 or not all(_finite(v) for v in air) or not _finite(quad) or quad < 0.0:
            raise ValueError("set_air: need 3 finite air velocities and a quadratic drag >= 0")
        if (any(air) or quad > 0.0) and not self.supports_wind:
            raise ValueError("wind and body drag need the rigid model (the paper model has no drag on v)")
        self._air, self._air_quad = air, float(quad)
        self._air_on = any(air) or self._air_quad > 0.0

    supports_wind = False

    def mass_inertia_scale(self) -> tuple[float, float]:
        return self._mass_scale, self._inertia_scale

    def step(self, w_cmd_rad_s) -> None:
        """Advance one dt_s with rotor speed commands (rad/s) for motors 1..6."""
        if self.crashed:
            self._steps += 1
            return
        raw = tuple(w_cmd_rad_s)
        if raw != self._raw_cmd or self._basis is None:
            self._rebase(raw)
        e0 = self._e
        e1 = e0 * self._a_full
        s0 = self._s0
        s1 = self._stage(e1)
        if not self.on_ground or s0[0] > self._g:
            self.on_ground = False
            z, vz, cos_tilt = self._integrate(s0, self._stage(e0 * self._a_half), s1, self.dt_s)
            if z >= 0.0 or cos_tilt < 0.0:
                self._contact(vz, cos_tilt)
        self._e = e1
        self._s0 = s1
        self._steps += 1

    def rotor_speeds(self) -> tuple[float, ...]:
        if self.crashed:
            return (0.0,) * N_ROTORS
        if self._basis is None:
            return self._w_now
        e, (c0, c1, c2, c3, c4, c5), (d0, d1, d2, d3, d4, d5) = self._e, self._cmd, self._d
        return (c0 + d0 * e, c1 + d1 * e, c2 + d2 * e, c3 + d3 * e, c4 + d4 * e, c5 + d5 * e)

    def truth(self) -> PlantTruth:
        return self._truth(self.time_s, self.rotor_speeds(), self._current_stage())

    # ---- motors -----------------------------------------------------------
    def _rebase(self, raw) -> None:
        """New command or new coefficients: restart the exact motor solution from now."""
        w_now = self.rotor_speeds()
        self._raw_cmd = raw
        # Lists into tuple(), not generators: this runs every HIL period.
        self._cmd = cmd = tuple([
            0.0 if not w > 0.0 else (m if w > m else float(w)) for w, m in zip(raw, self._w_max)])
        self._d = d = tuple([w - c for w, c in zip(w_now, cmd)])
        a, b, c = self._rotors.wrench_expansion(cmd, d)
        self._basis = self._normalize(a) + self._normalize(b) + self._normalize(c)
        self._e = 1.0
        self._s0 = self._stage(1.0)

    def _rebase_with(self, change) -> None:
        w_now = self.rotor_speeds()
        change()
        if self._basis is not None:
            raw = self._raw_cmd
            self._basis = None
            self._w_now = w_now
            self._rebase(raw)

    def _stage(self, e: float) -> tuple[float, ...]:
        """The model's normalised wrench A + B E + C E^2 at E = e^{-t/tau} (see _normalize)."""
        a0, a1, a2, a3, a4, a5, b0, b1, b2, b3, b4, b5, c0, c1, c2, c3, c4, c5 = self._basis
        return (a0 + e * (b0 + e * c0), a1 + e * (b1 + e * c1), a2 + e * (b2 + e * c2),
                a3 + e * (b3 + e * c3), a4 + e * (b4 + e * c4), a5 + e * (b5 + e * c5))

    def _current_stage(self) -> tuple[float, ...]:
        if self._basis is None:
            w = self._w_now
            return self._normalize(self._rotors.wrench_with_bias([x * x for x in w], w))
        return self._s0

    # ---- ground -----------------------------------------------------------
    def _contact(self, vz: float, cos_tilt: float) -> None:
        """The step ended on or below the ground, or upside down."""
        if cos_tilt < 0.0:
            tilt_deg = math.degrees(math.acos(max(-1.0, cos_tilt)))
            self._crash(f"attitude past 90 degrees (tilt {tilt_deg:.0f} deg)")
        elif vz > self.crash_speed_m_s:
            self._crash(f"touchdown at {vz:.2f} m/s (limit {self.crash_speed_m_s:g} m/s)")
        else:
            self.on_ground = True
            self._settle()

    def _crash(self, why: str) -> None:
        self.crashed = True
        self.crash_reason = f"t={(self._steps + 1) * self.dt_s:.3f} s: {why}"
        self._freeze()

    def _normalize(self, wrench) -> tuple[float, ...]:
        """(U1, U2, U3, U4, h_z) -> (U1/m, U2/Ix, U3/Iy, U4/Iz, h_z/Ix, h_z/Iy), what the RK4 reads."""
        u1, u2, u3, u4, hz = wrench
        m, (ix, iy, iz) = self._mass, self._inertia
        return (u1 / m, u2 / ix, u3 / iy, u4 / iz, hz / ix, hz / iy)

    # ---- supplied by the models -------------------------------------------
    def _update_constants(self) -> None:
        """Set self._mass, self._inertia and the model's constants from the scales."""
        raise NotImplementedError

    def _reset_body(self, p_W_m, yaw_rad, v_W_m_s, omega_B_rad_s) -> None:
        raise NotImplementedError

    def _integrate(self, s0, s_half, s1, h) -> tuple[float, float, float]:
        """One RK4 step of length h; returns (z_m, v_z_m_s, cos(tilt)) of the new state."""
        raise NotImplementedError

    def _settle(self) -> None:
        raise NotImplementedError

    def _freeze(self) -> None:
        raise NotImplementedError

    def _truth(self, time_s, rotor_speed, stage) -> PlantTruth:
        raise NotImplementedError
