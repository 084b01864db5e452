"""The rigid-body model: quaternion 6-DOF with rotor-level forces, fixed-step RK4.

Owns: the body dynamics of the "rigid" plant (DESIGN 3):
  p' = v,  m v' = R_WB (0, 0, -U1) - diag(k1, k2, k3) v_r - c |v_r| v_r + m g e_z,
  q' = 1/2 q (x) (0, omega),
  I omega' = (U2, U3, U4) - diag(k4, k5, k6) omega - omega x (I omega) - omega x h,
with the air-relative velocity v_r = v - v_air (wind, sim/physics/wind.py; zero by
default), c = rho C_d A / 2 an optional quadratic body drag (0 by default: the paper's
linear drag only), h = (0, 0, h_z), h_z = JH sum_i s_i W_i and the physical spin signs
s = -YAW_SIGN (sim/physics/rotors.py). -omega x h = (-h_z q, h_z p, 0) gives the
-JH Wbar theta' (roll) and +JH Wbar phi' (pitch) terms of Eq. (1) near hover.

The RK4 step is written out in scalars: this runs 1000 times per simulated
second and plain-float arithmetic is several times faster than numpy on
3-vectors or a generic derivative function. The position update uses p' = v
exactly: p_{n+1} = p + h v + h^2/6 (a1 + a2 + a3) is RK4's own combination.
Quaternion rates are carried as 2 q' (hence the h/4 and h/12 factors).

Frames: NED world, FRD body, q_WB (w, x, y, z). Units: SI.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math

from mqshared.rotations import euler_from_quat, quat_from_euler
from sim.physics.plant import Plant, PlantTruth
from sim.physics.rotors import SPIN_SIGN_PHYSICAL


class RigidPlant(Plant):
    spin_signs = SPIN_SIGN_PHYSICAL
    supports_wind = True

    def _update_constants(self) -> None:
        af = self.airframe
        self._mass = m = af.mass_kg * self._mass_scale
        self._inertia = ix, iy, iz = tuple(i * self._inertia_scale for i in af.inertia_kg_m2)
        k4, k5, k6 = af.angular_drag_n_m_s_rad
        k1, k2, k3 = af.linear_drag_n_s_m
        # omega' = u - (omega x I omega)/I - k omega/I - (omega x h)/I, per axis
        self._c = ((iz - iy) / ix, (ix - iz) / iy, (iy - ix) / iz,
                   k4 / ix, k5 / iy, k6 / iz, k1 / m, k2 / m, k3 / m, af.gravity_m_s2)

    def _reset_body(self, p_W_m, yaw_rad, v_W_m_s, omega_B_rad_s) -> None:
        self._x = [*p_W_m, *v_W_m_s, *quat_from_euler(0.0, 0.0, yaw_rad), *omega_B_rad_s]

    def _integrate(self, s0, s_half, s1, h) -> tuple[float, float, float]:
        kx, ky, kz, cx, cy, cz, dx, dy, dz, g = self._c
        px, py, pz, vx, vy, vz, qw, qx, qy, qz, wx, wy, wz = self._x
        ex, ey, ez = self._air_accel()
        hh = 0.5 * h
        hq = 0.25 * h
        t, ux, uy, uz, gx, gy = s0
        f = -2.0 * t
        a0 = -qx * wx - qy * wy - qz * wz
        a1 = qw * wx + qy * wz - qz * wy
        a2 = qw * wy - qx * wz + qz * wx
        a3 = qw * wz + qx * wy - qy * wx
        a4 = ux - wy * (gx + kx * wz) - cx * wx
        a5 = uy + wx * (gy - ky * wz) - cy * wy
        a6 = uz - kz * wx * wy - cz * wz
        a7 = f * (qx * qz + qw * qy) - dx * vx + ex
        a8 = f * (qy * qz - qw * qx) - dy * vy + ey
        a9 = f * (0.5 - qx * qx - qy * qy) - dz * vz + g + ez
        t, ux, uy, uz, gx, gy = s_half
        f = -2.0 * t
        Qw, Qx, Qy, Qz = qw + hq * a0, qx + hq * a1, qy + hq * a2, qz + hq * a3
        Wx, Wy, Wz = wx + hh * a4, wy + hh * a5, wz + hh * a6
        Vx, Vy, Vz = vx + hh * a7, vy + hh * a8, vz + hh * a9
        b0 = -Qx * Wx - Qy * Wy - Qz * Wz
        b1 = Qw * Wx + Qy * Wz - Qz * Wy
        b2 = Qw * Wy - Qx * Wz + Qz * Wx
        b3 = Qw * Wz + Qx * Wy - Qy * Wx
        b4 = ux - Wy * (gx + kx * Wz) - cx * Wx
        b5 = uy + Wx * (gy - ky * Wz) - cy * Wy
        b6 = uz - kz * Wx * Wy - cz * Wz
        b7 = f * (Qx * Qz + Qw * Qy) - dx * Vx + ex
        b8 = f * (Qy * Qz - Qw * Qx) - dy * Vy + ey
        b9 = f * (0.5 - Qx * Qx - Qy * Qy) - dz * Vz + g + ez
        Qw, Qx, Qy, Qz = qw + hq * b0, qx + hq * b1, qy + hq * b2, qz + hq * b3
        Wx, Wy, Wz = wx + hh * b4, wy + hh * b5, wz + hh * b6
        Vx, Vy, Vz = vx + hh * b7, vy + hh * b8, vz + hh * b9
        c0 = -Qx * Wx - Qy * Wy - Qz * Wz
        c1 = Qw * Wx + Qy * Wz - Qz * Wy
        c2 = Qw * Wy - Qx * Wz + Qz * Wx
        c3 = Qw * Wz + Qx * Wy - Qy * Wx
        c4 = ux - Wy * (gx + kx * Wz) - cx * Wx
        c5 = uy + Wx * (gy - ky * Wz) - cy * Wy
        c6 = uz - kz * Wx * Wy - cz * Wz
        c7 = f * (Qx * Qz + Qw * Qy) - dx * Vx + ex
        c8 = f * (Qy * Qz - Qw * Qx) - dy * Vy + ey
        c9 = f * (0.5 - Qx * Qx - Qy * Qy) - dz * Vz + g + ez
        t, ux, uy, uz, gx, gy = s1
        f = -2.0 * t
        Qw, Qx, Qy, Qz = qw + hh * c0, qx + hh * c1, qy + hh * c2, qz + hh * c3
        Wx, Wy, Wz = wx + h * c4, wy + h * c5, wz + h * c6
        Vx, Vy, Vz = vx + h * c7, vy + h * c8, vz + h * c9
        d0 = -Qx * Wx - Qy * Wy - Qz * Wz
        d1 = Qw * Wx + Qy * Wz - Qz * Wy
        d2 = Qw * Wy - Qx * Wz + Qz * Wx
        d3 = Qw * Wz + Qx * Wy - Qy * Wx
        d4 = ux - Wy * (gx + kx * Wz) - cx * Wx
        d5 = uy + Wx * (gy - ky * Wz) - cy * Wy
        d6 = uz - kz * Wx * Wy - cz * Wz
        d7 = f * (Qx * Qz + Qw * Qy) - dx * Vx + ex
        d8 = f * (Qy * Qz - Qw * Qx) - dy * Vy + ey
        d9 = f * (0.5 - Qx * Qx - Qy * Qy) - dz * Vz + g + ez
        h6 = h / 6.0
        h12 = h / 12.0
        h26 = h * h / 6.0
        qw += h12 * (a0 + 2.0 * (b0 + c0) + d0)
        qx += h12 * (a1 + 2.0 * (b1 + c1) + d1)
        qy += h12 * (a2 + 2.0 * (b2 + c2) + d2)
        qz += h12 * (a3 + 2.0 * (b3 + c3) + d3)
        # RK4 does not preserve |q| = 1; the drift is O(h^5) per step, so
        # renormalising keeps the order.
        n = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        qx, qy = qx * n, qy * n
        pz += h * vz + h26 * (a9 + b9 + c9)
        vz += h6 * (a9 + 2.0 * (b9 + c9) + d9)
        self._x = [
            px + h * vx + h26 * (a7 + b7 + c7),
            py + h * vy + h26 * (a8 + b8 + c8),
            pz,
            vx + h6 * (a7 + 2.0 * (b7 + c7) + d7),
            vy + h6 * (a8 + 2.0 * (b8 + c8) + d8),
            vz,
            qw * n, qx, qy, qz * n,
            wx + h6 * (a4 + 2.0 * (b4 + c4) + d4),
            wy + h6 * (a5 + 2.0 * (b5 + c5) + d5),
            wz + h6 * (a6 + 2.0 * (b6 + c6) + d6),
        ]
        return pz, vz, 1.0 - 2.0 * (qx * qx + qy * qy)

    def _air_accel(self) -> tuple[float, float, float]:
        """The wind's part of the drag, per unit mass, held over one step: the linear drag
        -k (v - v_air) is -k v (integrated exactly by RK4 above) plus k v_air, and the
        quadratic drag -c |v - v_air| (v - v_air) / m is taken at the step's start."""
        if not self._air_on:
            return 0.0, 0.0, 0.0
        dx, dy, dz = self._c[6:9]
        ax, ay, az = self._air
        ex, ey, ez = dx * ax, dy * ay, dz * az
        if self._air_quad > 0.0:
            _, _, _, vx, vy, vz = self._x[:6]
            rx, ry, rz = vx - ax, vy - ay, vz - az
            c = self._air_quad * math.sqrt(rx * rx + ry * ry + rz * rz) / self._mass
            ex, ey, ez = ex - c * rx, ey - c * ry, ez - c * rz
        return ex, ey, ez

    def _yaw(self) -> float:
        _, _, _, _, _, _, w, x, y, z, _, _, _ = self._x
        return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))

    def _settle(self) -> None:
        x = self._x
        self._x = [x[0], x[1], 0.0, 0.0, 0.0, 0.0, *quat_from_euler(0.0, 0.0, self._yaw()), 0.0, 0.0, 0.0]

    def _freeze(self) -> None:
        x = self._x
        self._x = [x[0], x[1], min(x[2], 0.0), 0.0, 0.0, 0.0, *x[6:10], 0.0, 0.0, 0.0]

    def _truth(self, time_s, rotor_speed, stage) -> PlantTruth:
        px, py, pz, vx, vy, vz, qw, qx, qy, qz, wx, wy, wz = self._x
        q = (qw, qx, qy, qz)
        g = self._c[9]
        if self.on_ground or self.crashed:
            ax = ay = az = 0.0
        else:
            dx, dy, dz = self._c[6:9]
            ex, ey, ez = self._air_accel()
            f = -2.0 * stage[0]
            ax = f * (qx * qz + qw * qy) - dx * vx + ex
            ay = f * (qy * qz - qw * qx) - dy * vy + ey
            az = f * (0.5 - qx * qx - qy * qy) - dz * vz + g + ez
        # specific force R_WB^T (a - g e_z), written out (rows of R_WB are columns here)
        fz = az - g
        return PlantTruth(
            time_s=time_s,
            p_W_m=(px, py, pz),
            v_W_m_s=(vx, vy, vz),
            a_W_m_s2=(ax, ay, az),
            q_WB=q,
            euler_rad=euler_from_quat(q),
            omega_B_rad_s=(wx, wy, wz),
            specific_force_B_m_s2=(
                (1.0 - 2.0 * (qy * qy + qz * qz)) * ax + 2.0 * (qx * qy + qw * qz) * ay + 2.0 * (qx * qz - qw * qy) * fz,
                2.0 * (qx * qy - qw * qz) * ax + (1.0 - 2.0 * (qx * qx + qz * qz)) * ay + 2.0 * (qy * qz + qw * qx) * fz,
                2.0 * (qx * qz + qw * qy) * ax + 2.0 * (qy * qz - qw * qx) * ay + (1.0 - 2.0 * (qx * qx + qy * qy)) * fz,
            ),
            rotor_speed_rad_s=rotor_speed,
            on_ground=self.on_ground,
            crashed=self.crashed,
            crash_reason=self.crash_reason,
        )
