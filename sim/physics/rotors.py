"""Rotor forces of the modified quadrotor: Eq. (3)/(5) and the gyroscopic momentum.

Owns: the rotor set built from the airframe's rotor table (mqshared.airframe
rotor_table: positions, spin and reaction signs, coefficients), the faulty
effectiveness matrix of Eq. (5) (virtual controls U1..U4 from the squared rotor
speeds), the gyroscopic momentum, and a documented hover equilibrium.

Rotor i pushes (1 - beta_i) K_t,i W_i^2 along -z_B from its position r_i and
exerts (1 - beta_i) s_i K_d,i W_i^2 about z_B (s_i its reaction sign). The
moment r x F of a thrust t_i at (x_i, y_i, z_i) along -z_B is (-y_i t_i, x_i t_i, 0),
which gives exactly Eq. (3): U2 = l Kt (W1^2 - W3^2), U3 = l Kt (W4^2 - W2^2).
RotorModel.wrench is that sum unrolled for six rotors (the fast path the plant
steps with); wrench_general is the same sum over the table, any rotor count.

Spin signs (rotor angular momentum about +z_B per unit W_i):
- physical: a rotor's reaction torque opposes its spin, so s_i = -YAW_SIGN[i] =
  (+1, -1, +1, -1, -1, +1);
- paper, Eq. (2) as written: Wbar = W1 - W2 + W3 - W4 + W5 - W6. Its coaxial
  signs contradict its own yaw row of Eq. (3) (an erratum; the rigid model uses
  the physical signs, the paper model Eq. (2)).
beta scales thrust and reaction torque only: a damaged blade still spins, so its
angular momentum JH W_i is unchanged.

Frames: FRD body. Units: SI (rad/s, N, N m).
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math

from mqshared.airframe import N_ROTORS, SPIN_SIGN_EQ2, SPIN_SIGN_PHYSICAL, Airframe, rotor_table

SPIN_SIGN_PAPER = SPIN_SIGN_EQ2
HEALTHY = (0.0,) * N_ROTORS
# How a loss beta_i acts (scenario key fault_model; sim --fault-model):
# "rotor" scales rotor i's thrust and reaction torque by (1 - beta_i) (Eq. 4-5, physical);
# "box1_literal" leaves the rotors healthy and subtracts the paper's Box 1 terms as written,
#   beta_i times rotor i's column of Eq. (5) WITHOUT W_i^2 (dimensionally wrong, ~1e-6 N);
# "hover_bias" subtracts the same column times W_i^2 frozen at rotor i's speed when its loss
#   was set (a constant wrench, the lost share of the thrust and torque of that moment).
FAULT_MODELS = ("rotor", "box1_literal", "hover_bias")


def effectiveness_matrix(airframe: Airframe, losses=HEALTHY) -> tuple[tuple[float, ...], ...]:
    """Rows U1..U4 of Eq. (5): U = B (W1^2 .. W6^2) with effectiveness (1 - beta_i),
    from the airframe's rotor table (row i: r_i x the thrust along -z_B, the reaction)."""
    table = rotor_table(airframe)
    eff = [1.0 - b for b in losses]
    thrust = [e * r.thrust_coeff_n_s2 for e, r in zip(eff, table)]
    return (
        tuple(thrust),
        tuple(-r.position_B_m[1] * t for r, t in zip(table, thrust)),
        tuple(r.position_B_m[0] * t for r, t in zip(table, thrust)),
        tuple(r.reaction_sign * e * r.drag_torque_coeff_n_m_s2 for r, e in zip(table, eff)),
    )


def hover_speeds(airframe: Airframe) -> tuple[float, ...]:
    """Rotor speeds (rad/s) of a healthy hover with U1 = m g and U2 = U3 = U4 = 0.

    The equilibrium: each peripheral rotor gives the same thrust, half the
    smallest peripheral maximum (the middle of its W^2 range, so roll and pitch
    authority is symmetric); the coaxial pair carries the rest of the weight and
    cancels the peripherals' net reaction torque (equal speeds when its two
    rotors are alike and Kd/Kt is the same on every peripheral rotor).
    Raises ValueError if that equilibrium violates a rotor limit.
    """
    r, sign = airframe.rotors, [rotor.reaction_sign for rotor in rotor_table(airframe)]
    kt, kd, wmax = r.thrust_coeff_n_s2, r.drag_torque_coeff_n_m_s2, r.speed_max_rad_s
    t_peripheral = 0.5 * min(kt[i] * wmax[i] ** 2 for i in range(4))
    w2 = [t_peripheral / kt[i] for i in range(4)]
    yaw_peripheral = sum(sign[i] * kd[i] * w2[i] for i in range(4))
    thrust_rest = airframe.mass_kg * airframe.gravity_m_s2 - 4.0 * t_peripheral
    # kt5 x5 + kt6 x6 = thrust_rest and s5 kd5 x5 + s6 kd6 x6 = -yaw_peripheral
    a, b = kt[4], kt[5]
    c, d = sign[4] * kd[4], sign[5] * kd[5]
    det = a * d - b * c
    if det == 0.0:
        raise ValueError("hover_speeds: the coaxial pair cannot balance yaw (equal reaction signs)")
    x5 = (thrust_rest * d + b * yaw_peripheral) / det
    x6 = (-a * yaw_peripheral - c * thrust_rest) / det
    speeds = [math.sqrt(x) for x in w2]
    for i, x in ((4, x5), (5, x6)):
        if x < 0.0 or x > wmax[i] ** 2:
            raise ValueError(f"hover_speeds: motor {i + 1} would need W^2 = {x:.4g}, outside [0, {wmax[i]:g}^2]")
        speeds.append(math.sqrt(x))
    return tuple(speeds)


class RotorModel:
    """Wrench (U1..U4) and gyroscopic momentum from six rotor speeds, for one set of losses."""

    def __init__(self, airframe: Airframe, spin_signs: tuple[float, ...], fault_model: str = "rotor"):
        if fault_model not in FAULT_MODELS:
            raise ValueError(f"unknown fault model {fault_model!r} (expected {', '.join(FAULT_MODELS)})")
        self.airframe = airframe
        self.fault_model = fault_model
        self.spin_signs = tuple(float(s) for s in spin_signs)
        self.table = rotor_table(airframe)
        self._gyro = tuple(airframe.rotor_inertia_kg_m2 * s for s in self.spin_signs)
        self.set_losses(HEALTHY, (0.0,) * N_ROTORS)

    def set_losses(self, losses, frozen_w_sq) -> None:
        """New losses; ``frozen_w_sq`` (W_i^2 when rotor i's loss was set) serves hover_bias."""
        self.losses = tuple(float(b) for b in losses)
        physical = self.fault_model == "rotor"
        self.rows = effectiveness_matrix(self.airframe, self.losses if physical else HEALTHY)
        self._coeffs = sum(self.rows, ()) + self._gyro
        lost = effectiveness_matrix(self.airframe, tuple(1.0 - b for b in self.losses))
        x = (1.0,) * N_ROTORS if self.fault_model == "box1_literal" else tuple(frozen_w_sq)
        self.bias = (0.0,) * 4 if physical else tuple(
            math.fsum(c * xi for c, xi in zip(row, x)) for row in lost)

    def wrench_with_bias(self, w_sq, w) -> tuple[float, float, float, float, float]:
        """wrench() minus the fault model's constant wrench (zero for "rotor")."""
        u1, u2, u3, u4, hz = self.wrench(w_sq, w)
        b1, b2, b3, b4 = self.bias
        return (u1 - b1, u2 - b2, u3 - b3, u4 - b4, hz)

    def wrench_expansion(self, c, d) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
        """The wrenches A, B, C with wrench(W^2, W) = A + B E + C E^2 for W = c + d E.

        W^2 = c^2 + 2 c d E + d^2 E^2 and W = c + d E, per rotor: A = wrench(c^2, c)
        (less the fault model's constant wrench), B = wrench(2 c d, d), C = wrench(d^2, 0).
        """
        c0, c1, c2, c3, c4, c5 = c
        d0, d1, d2, d3, d4, d5 = d
        return (self.wrench_with_bias((c0 * c0, c1 * c1, c2 * c2, c3 * c3, c4 * c4, c5 * c5), c),
                self.wrench((2.0 * c0 * d0, 2.0 * c1 * d1, 2.0 * c2 * d2, 2.0 * c3 * d3, 2.0 * c4 * d4,
                             2.0 * c5 * d5), d),
                self.wrench((d0 * d0, d1 * d1, d2 * d2, d3 * d3, d4 * d4, d5 * d5), HEALTHY))

    def wrench(self, w_sq, w) -> tuple[float, float, float, float, float]:
        """(U1, U2, U3, U4, h_z) for squared speeds ``w_sq`` and speeds ``w``.

        h_z = JH sum s_i W_i is the rotors' angular momentum along +z_B (kg m^2/s).
        Squares and speeds are separate arguments because the motor model feeds
        this with combinations of basis terms, not only with true squares.
        """
        # Written out for six rotors: a generator per sum cost ~7 us a call, and the
        # sim calls this three times per control period. Left to right from 0.0, the
        # same additions, in the same order, as sum() on Python 3.11.
        q0, q1, q2, q3, q4, q5 = w_sq
        w0, w1, w2, w3, w4, w5 = w
        (t0, t1, t2, t3, t4, t5, r0, r1, r2, r3, r4, r5, p0, p1, p2, p3, p4, p5,
         y0, y1, y2, y3, y4, y5, g0, g1, g2, g3, g4, g5) = self._coeffs
        return (
            0.0 + t0 * q0 + t1 * q1 + t2 * q2 + t3 * q3 + t4 * q4 + t5 * q5,
            0.0 + r0 * q0 + r1 * q1 + r2 * q2 + r3 * q3 + r4 * q4 + r5 * q5,
            0.0 + p0 * q0 + p1 * q1 + p2 * q2 + p3 * q3 + p4 * q4 + p5 * q5,
            0.0 + y0 * q0 + y1 * q1 + y2 * q2 + y3 * q3 + y4 * q4 + y5 * q5,
            0.0 + g0 * w0 + g1 * w1 + g2 * w2 + g3 * w3 + g4 * w4 + g5 * w5,
        )

    def wrench_general(self, w_sq, w) -> tuple[float, float, float, float, float]:
        """wrench() summed over the rotor table, for any number of rotors: force and
        r x F per rotor, reaction torque, momentum. The fast path is checked against it."""
        jh = self.airframe.rotor_inertia_kg_m2
        eff = [1.0 if self.fault_model != "rotor" else 1.0 - b for b in self.losses]
        u = [0.0, 0.0, 0.0, 0.0, 0.0]
        for r, e, q, wi, spin in zip(self.table, eff, w_sq, w, self.spin_signs):
            t = e * r.thrust_coeff_n_s2 * q
            x, y, _ = r.position_B_m
            u[0] += t
            u[1] -= y * t                   # (r x (0, 0, -t))_x
            u[2] += x * t                   # (r x (0, 0, -t))_y
            u[3] += r.reaction_sign * e * r.drag_torque_coeff_n_m_s2 * q
            u[4] += jh * spin * wi
        return tuple(u)
