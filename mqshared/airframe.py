"""The airframe schema of the modified quadrotor (paper Sec. 2 and 5).

Owns: the frozen dataclass that both the plant (its TRUE parameters, from
configs/airframes/) and the autopilot (its NOMINAL copy, from configs/autopilot/)
load, and the constant layout facts of DESIGN 2:

- motors 1..4 are peripheral at distance ``arm_length_m`` from the centre of mass:
  1 left (-y_B), 2 back (-x_B), 3 right (+y_B), 4 front (+x_B); 5 and 6 are the
  central coaxial pair on the z_B axis;
- each rotor pushes along -z_B (FRD) with thrust K_t,i W_i^2 and exerts a
  reaction torque about z_B of YAW_SIGN[i] K_d,i W_i^2, so that Eq. (3) reads
  U2 = l Kt (W1^2 - W3^2), U3 = l Kt (W4^2 - W2^2),
  U4 = Kd (-W1^2 + W2^2 - W3^2 + W4^2) + K'd (W5^2 - W6^2);
- each rotor spins with SPIN sign s_i (its angular momentum JH W_i s_i along +z_B).
  Physically a reaction torque opposes the spin, s_i = -YAW_SIGN[i] (the default,
  SPIN_SIGN_PHYSICAL); the paper's Eq. (2) writes the pair's signs the other way
  (SPIN_SIGN_EQ2), which a nominal airframe may state to match the paper plant.

Frames: FRD body. Units: SI, suffixed on every key.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from mqshared.strict_yaml import load_file

N_ROTORS = 6
# Reaction-torque sign about +z_B per motor (Eq. 3 yaw row). A rotor whose
# reaction is +z_B spins counter-clockwise seen from above.
YAW_SIGN = (-1.0, 1.0, -1.0, 1.0, 1.0, -1.0)
# Unit position of each rotor in the body xy-plane, times arm_length_m (FRD).
ROTOR_XY_UNIT = ((0.0, -1.0), (-1.0, 0.0), (0.0, 1.0), (1.0, 0.0), (0.0, 0.0), (0.0, 0.0))
SPIN_SIGN_PHYSICAL = tuple(-s for s in YAW_SIGN)
# Eq. (2) as written: Wbar = W1 - W2 + W3 - W4 + W5 - W6.
SPIN_SIGN_EQ2 = (1.0, -1.0, 1.0, -1.0, 1.0, -1.0)


def _pos(**kw):
    """A non-negative number; the default ceiling is far beyond any multirotor (a hostile
    file's 1e300 is refused here, not overflowed in the physics)."""
    return field(metadata={"min": 0.0, "max": 1e6, **kw})


@dataclass(frozen=True)
class Rotors:
    """Per-rotor coefficients, index i-1 for motor i."""

    thrust_coeff_n_s2: tuple[float, float, float, float, float, float] = _pos()
    drag_torque_coeff_n_m_s2: tuple[float, float, float, float, float, float] = _pos()
    speed_max_rad_s: tuple[float, float, float, float, float, float] = _pos()
    time_constant_s: float = _pos()
    # Spin sign per rotor, +1 or -1 (see the module docstring; each model checks the pattern).
    spin_sign: tuple[float, float, float, float, float, float] = field(
        default=SPIN_SIGN_PHYSICAL, metadata={"min": -1.0, "max": 1.0})


@dataclass(frozen=True)
class Airframe:
    """Rigid-body and rotor parameters of the modified quadrotor."""

    mass_kg: float = field(metadata={"min": 1e-3, "max": 1e4})
    arm_length_m: float = _pos()
    inertia_kg_m2: tuple[float, float, float] = field(metadata={"min": 1e-6, "max": 1e4})
    rotor_inertia_kg_m2: float = _pos()
    linear_drag_n_s_m: tuple[float, float, float] = _pos()
    angular_drag_n_m_s_rad: tuple[float, float, float] = _pos()
    gravity_m_s2: float = _pos()
    rotors: Rotors


@dataclass(frozen=True, slots=True)
class RotorSpec:
    """One row of the airframe's rotor table (FRD body, SI): where rotor i sits, how it
    turns and what it gives. It pushes K_t W^2 along -z_B from ``position_B_m``."""

    position_B_m: tuple[float, float, float]
    reaction_sign: float            # reaction torque about +z_B per K_d W^2 (YAW_SIGN)
    spin_sign: float                # angular momentum along +z_B per JH W (rotors.spin_sign)
    thrust_coeff_n_s2: float
    drag_torque_coeff_n_m_s2: float
    speed_max_rad_s: float


def rotor_table(airframe: Airframe) -> tuple[RotorSpec, ...]:
    """The rotor table of ``airframe``, motor i at index i-1: the layout of DESIGN 2
    (ROTOR_XY_UNIT times arm_length_m, YAW_SIGN) with the file's per-rotor coefficients."""
    r, l_m = airframe.rotors, airframe.arm_length_m
    return tuple(RotorSpec((ux * l_m, uy * l_m, 0.0), YAW_SIGN[i], r.spin_sign[i], r.thrust_coeff_n_s2[i],
                           r.drag_torque_coeff_n_m_s2[i], r.speed_max_rad_s[i])
                 for i, (ux, uy) in enumerate(ROTOR_XY_UNIT))


def load_airframe(path: str | Path) -> Airframe:
    """Load an airframe file strictly (unknown or missing keys raise ConfigError)."""
    return load_file(path, Airframe)
