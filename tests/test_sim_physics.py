"""Exact tests of the plant: free fall, hover, rotor signs (Eq. 3/5), gyroscopics, RK4 order, ground."""
import dataclasses
import math

import numpy as np
import pytest

from mqshared.airframe import load_airframe
from sim.physics import (
    SPIN_SIGN_PAPER,
    SPIN_SIGN_PHYSICAL,
    effectiveness_matrix,
    hover_speeds,
    make_plant,
)

AF = load_airframe("configs/airframes/modified_quadrotor.yaml")
MODELS = ("rigid", "paper")
G = AF.gravity_m_s2


def no_drag(af=AF):
    return dataclasses.replace(af, linear_drag_n_s_m=(0.0, 0.0, 0.0), angular_drag_n_m_s_rad=(0.0, 0.0, 0.0))


def run(plant, w, n):
    for _ in range(n):
        plant.step(w)
    return plant.truth()


@pytest.mark.parametrize("model", MODELS)
def test_free_fall_is_g_t2_over_2(model):
    plant = make_plant(model, no_drag())
    plant.reset(p_W_m=(1.0, 2.0, -100.0))
    t = run(plant, (0.0,) * 6, 1500)
    assert plant.time_s == pytest.approx(1.5, abs=1e-12)
    assert t.p_W_m[2] == pytest.approx(-100.0 + 0.5 * G * 1.5 ** 2, abs=1e-10)
    assert t.v_W_m_s[2] == pytest.approx(G * 1.5, abs=1e-10)
    assert t.p_W_m[:2] == (1.0, 2.0)
    # free fall: the accelerometer reads zero specific force
    assert np.allclose(t.specific_force_B_m_s2, 0.0, atol=1e-12)


@pytest.mark.parametrize("model", MODELS)
def test_free_fall_with_linear_drag_matches_the_closed_form(model):
    plant = make_plant(model, AF)
    plant.reset(p_W_m=(0.0, 0.0, -100.0))
    t = run(plant, (0.0,) * 6, 2000)
    c = AF.linear_drag_n_s_m[2] / AF.mass_kg
    # z = g/c^2 (c t - 1 + e^{-c t}); expm1 avoids the cancellation of the naive form
    z = -100.0 + G / c ** 2 * (c * 2.0 + math.expm1(-c * 2.0))
    assert t.p_W_m[2] == pytest.approx(z, abs=1e-9)
    assert t.v_W_m_s[2] == pytest.approx(G / c * (1.0 - math.exp(-c * 2.0)), abs=1e-9)


def test_hover_speeds_are_an_equilibrium_of_eq3():
    w = hover_speeds(AF)
    B = np.array(effectiveness_matrix(AF))
    u = B @ np.square(w)
    assert u[0] == pytest.approx(AF.mass_kg * G, rel=1e-14)
    assert np.allclose(u[1:], 0.0, atol=1e-15)
    # documented choice: peripherals at half their maximum thrust, pair equal
    assert w[0] == pytest.approx(AF.rotors.speed_max_rad_s[0] / math.sqrt(2.0))
    assert w[4] == pytest.approx(w[5]) and w[4] < AF.rotors.speed_max_rad_s[4]


@pytest.mark.parametrize("model", MODELS)
def test_hover_holds_with_zero_acceleration(model):
    w = hover_speeds(AF)
    plant = make_plant(model, AF)
    plant.reset(p_W_m=(0.0, 0.0, -3.0), yaw_rad=0.7, rotor_speed_rad_s=w)
    t = plant.truth()
    assert np.allclose(t.a_W_m_s2, 0.0, atol=1e-12)
    assert np.allclose(t.specific_force_B_m_s2, (0.0, 0.0, -G), atol=1e-12)
    t = run(plant, w, 2000)
    assert np.allclose(t.p_W_m, (0.0, 0.0, -3.0), atol=1e-9)
    assert np.allclose(t.omega_B_rad_s, 0.0, atol=1e-12)
    assert t.euler_rad[2] == pytest.approx(0.7, abs=1e-12)
    assert not t.on_ground and not t.crashed


def test_effectiveness_matrix_is_eq5_literally():
    beta = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    kt, ktc = 7e-7, 8e-6
    kd, kdc = 1e-8, 4e-7
    l_m = 0.25
    e = [1 - b for b in beta]
    expected = [
        [kt * e[0], kt * e[1], kt * e[2], kt * e[3], ktc * e[4], ktc * e[5]],
        [l_m * kt * e[0], 0, -l_m * kt * e[2], 0, 0, 0],
        [0, -l_m * kt * e[1], 0, l_m * kt * e[3], 0, 0],
        [-kd * e[0], kd * e[1], -kd * e[2], kd * e[3], kdc * e[4], -kdc * e[5]],
    ]
    assert np.allclose(effectiveness_matrix(AF, beta), expected, rtol=1e-14, atol=0)


def test_rotor_wrench_is_the_effectiveness_matrix_and_its_expansion_is_exact():
    from sim.physics.rotors import RotorModel
    beta = (0.95, 0.95, 0.0, 0.2, 0.5, 0.0)
    rotors = RotorModel(AF, SPIN_SIGN_PHYSICAL)
    rotors.set_losses(beta, (0.0,) * 6)
    B = np.array(effectiveness_matrix(AF, beta))
    rng = np.random.default_rng(7)
    for _ in range(20):
        w = rng.uniform(0.0, 1500.0, 6)
        got = rotors.wrench(tuple(w * w), tuple(w))
        h_z = AF.rotor_inertia_kg_m2 * float(np.dot(SPIN_SIGN_PHYSICAL, w))
        assert np.allclose(got, [*(B @ (w * w)), h_z], rtol=1e-13, atol=1e-18)
        # W = c + d E: the three wrenches are those of c^2, 2 c d and d^2, to the bit,
        # and A + B E + C E^2 is the wrench of W at any E
        c, d = tuple(rng.uniform(0.0, 1500.0, 6)), tuple(rng.uniform(-500.0, 500.0, 6))
        a, b, cc = rotors.wrench_expansion(c, d)
        assert a == rotors.wrench([x * x for x in c], c)
        assert b == rotors.wrench([2.0 * x * y for x, y in zip(c, d)], d)
        assert cc == rotors.wrench([y * y for y in d], (0.0,) * 6)
        e = 0.37
        we = [x + y * e for x, y in zip(c, d)]
        direct = rotors.wrench([x * x for x in we], we)
        assert np.allclose([p + q * e + r * e * e for p, q, r in zip(a, b, cc)], direct, rtol=1e-12, atol=1e-15)


def test_losing_rotors_1_and_3_zeroes_the_roll_row():
    B = np.array(effectiveness_matrix(AF, (1.0, 0.0, 1.0, 0.0, 0.0, 0.0)))
    assert np.all(B[1] == 0.0)
    assert np.linalg.matrix_rank(B) == 3
    assert np.linalg.matrix_rank(np.array(effectiveness_matrix(AF))) == 4
    plant = make_plant("rigid", AF)
    plant.set_loss(1, 1.0)
    plant.set_loss(3, 1.0)
    rng = np.random.default_rng(3)
    for _ in range(5):
        # W2 = W4: no pitch rate, so neither the gyroscopic nor the Euler term
        # can feed roll; any roll would come from rotors 1 and 3
        w = rng.uniform(0, 1500, 6)
        w[3] = w[1]
        plant.reset(p_W_m=(0, 0, -10), rotor_speed_rad_s=tuple(w))
        t = run(plant, tuple(w), 50)
        assert t.omega_B_rad_s[0] == 0.0 and t.omega_B_rad_s[2] != 0.0


# motor i alone raised above hover -> sign of (roll, pitch, yaw) acceleration (Eq. 3)
ROTOR_SIGNS = {1: (1, 0, -1), 2: (0, -1, 1), 3: (-1, 0, -1), 4: (0, 1, 1), 5: (0, 0, 1), 6: (0, 0, -1)}


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("motor", sorted(ROTOR_SIGNS))
def test_torque_sign_of_each_rotor(model, motor):
    w = list(hover_speeds(AF))
    w[motor - 1] += 50.0
    plant = make_plant(model, no_drag())
    plant.reset(p_W_m=(0, 0, -10), rotor_speed_rad_s=w)
    t = run(plant, w, 1)
    B = np.array(effectiveness_matrix(AF))
    u = B @ np.square(w)
    h = plant.dt_s
    expected = [h * u[axis + 1] / AF.inertia_kg_m2[axis] for axis in range(3)]
    for axis in range(3):
        sign = ROTOR_SIGNS[motor][axis]
        rate = t.omega_B_rad_s[axis]
        if sign == 0:
            # only second-order coupling (gyroscopic, Euler) within the step
            assert abs(rate) < 1e-3 * max(abs(e) for e in expected)
        else:
            assert np.sign(rate) == sign
            # after one step omega = h * U / I to first order
            assert rate == pytest.approx(expected[axis], rel=1e-3)


@pytest.mark.parametrize("model", MODELS)
def test_coaxial_imbalance_yaws_at_the_eq3_rate(model):
    w = list(hover_speeds(AF))
    w[4], w[5] = w[4] + 30.0, w[5] - 30.0
    plant = make_plant(model, no_drag())
    plant.reset(p_W_m=(0, 0, -10), rotor_speed_rad_s=w)
    t = run(plant, w, 100)
    kdc = AF.rotors.drag_torque_coeff_n_m_s2[4]
    r_dot = kdc * (w[4] ** 2 - w[5] ** 2) / AF.inertia_kg_m2[2]
    assert r_dot > 0
    assert t.omega_B_rad_s[2] == pytest.approx(0.1 * r_dot, rel=1e-9)
    assert abs(t.omega_B_rad_s[0]) < 1e-12 and abs(t.omega_B_rad_s[1]) < 1e-12


def test_spin_signs_physical_and_paper():
    assert SPIN_SIGN_PHYSICAL == (1.0, -1.0, 1.0, -1.0, -1.0, 1.0)
    assert SPIN_SIGN_PAPER == (1.0, -1.0, 1.0, -1.0, 1.0, -1.0)


@pytest.mark.parametrize("model,motor,h_sign", [
    ("rigid", 1, 1), ("rigid", 5, -1), ("paper", 1, 1), ("paper", 5, 1), ("rigid", 6, 1), ("paper", 6, -1)])
def test_gyroscopic_coupling_sign(model, motor, h_sign):
    # A rotor with beta = 1 keeps spinning (momentum JH W) but gives no force, so
    # only the gyroscopic term acts: roll'' = -h_z q / Ix, pitch'' = +h_z p / Iy.
    speed = 1000.0
    w = [0.0] * 6
    w[motor - 1] = speed
    hz = h_sign * AF.rotor_inertia_kg_m2 * speed
    for omega, axis, expected in (((0.0, 0.2, 0.0), 0, -hz * 0.2 / AF.inertia_kg_m2[0]),
                                  ((0.2, 0.0, 0.0), 1, hz * 0.2 / AF.inertia_kg_m2[1])):
        plant = make_plant(model, no_drag())
        plant.set_loss(motor, 1.0)
        plant.reset(p_W_m=(0, 0, -10), rotor_speed_rad_s=w, omega_B_rad_s=omega)
        t = run(plant, w, 1)
        assert t.omega_B_rad_s[axis] / plant.dt_s == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("model", MODELS)
def test_rk4_converges_with_order_four(model):
    def final_state(dt):
        plant = make_plant(model, AF, dt_s=dt)
        w0 = hover_speeds(AF)
        plant.reset(p_W_m=(0, 0, -50), v_W_m_s=(1.0, -0.5, 0.2), rotor_speed_rad_s=w0,
                    omega_B_rad_s=(1.5, -1.0, 2.0))
        cmd = (1400.0, 900.0, 700.0, 1200.0, 1300.0, 1000.0)
        for _ in range(round(0.32 / dt)):
            plant.step(cmd)
        t = plant.truth()
        return np.array([*t.p_W_m, *t.v_W_m_s, *t.q_WB, *t.omega_B_rad_s])

    x1, x2, x3 = final_state(0.008), final_state(0.004), final_state(0.002)
    order = math.log2(np.linalg.norm(x1 - x2) / np.linalg.norm(x2 - x3))
    assert 3.8 < order < 4.3


@pytest.mark.parametrize("model", MODELS)
def test_paper_signs_near_hover_x_follows_minus_g_theta_y_plus_g_phi(model):
    w = hover_speeds(AF)
    for omega, check in (((0.0, 0.2, 0.0), "x"), ((0.2, 0.0, 0.0), "y")):
        plant = make_plant(model, AF)
        plant.reset(p_W_m=(0, 0, -10), rotor_speed_rad_s=w, omega_B_rad_s=omega)
        t = run(plant, w, 50)
        phi, theta, _ = t.euler_rad
        if check == "x":
            assert theta > 0.009
            assert t.a_W_m_s2[0] == pytest.approx(-G * theta, rel=2e-3)
        else:
            assert phi > 0.009
            assert t.a_W_m_s2[1] == pytest.approx(G * phi, rel=2e-3)


def test_motor_lag_is_first_order_and_clamped():
    plant = make_plant("rigid", AF)
    plant.reset()
    cmd = (500.0, 5000.0, float("nan"), -3.0, 1000.0, 1000.0)
    t = run(plant, cmd, 40)
    tau = AF.rotors.time_constant_s
    f = 1.0 - math.exp(-0.04 / tau)
    assert t.rotor_speed_rad_s == pytest.approx((500 * f, 1500 * f, 0.0, 0.0, 1000 * f, 1000 * f), rel=1e-12)


@pytest.mark.parametrize("model", MODELS)
def test_ground_rest_liftoff_and_gentle_landing(model):
    plant = make_plant(model, AF)
    plant.reset(yaw_rad=0.3)
    assert plant.truth().on_ground
    # below weight, with a strong roll and yaw imbalance: no sinking, sliding or spinning
    t = run(plant, (1500.0, 0.0, 0.0, 0.0, 1150.0, 900.0), 500)
    assert t.on_ground and t.p_W_m == (0.0, 0.0, 0.0) and t.omega_B_rad_s == (0.0, 0.0, 0.0)
    assert t.euler_rad == pytest.approx((0.0, 0.0, 0.3), abs=1e-12)
    assert np.allclose(t.specific_force_B_m_s2, (0.0, 0.0, -G), atol=1e-12)
    # above weight: lifts off
    w = hover_speeds(AF)
    t = run(plant, tuple(x * 1.05 for x in w), 1000)
    assert not t.on_ground and t.p_W_m[2] < -0.3 and t.v_W_m_s[2] < -0.8
    # descend at 6 % below hover thrust: a gentle touchdown rests, level, without crashing
    t = run(plant, tuple(x * 0.97 for x in w), 5000)
    assert t.on_ground and not t.crashed and t.p_W_m[2] == 0.0 and t.v_W_m_s == (0.0, 0.0, 0.0)
    assert t.euler_rad[:2] == (0.0, 0.0)


@pytest.mark.parametrize("model", MODELS)
def test_hard_touchdown_is_a_crash_and_freezes(model):
    plant = make_plant(model, AF, crash_speed_m_s=2.0)
    plant.reset(p_W_m=(0, 0, -5.0))
    t = run(plant, (0.0,) * 6, 2000)
    assert t.crashed and "touchdown" in t.crash_reason and "limit 2 m/s" in t.crash_reason
    assert t.p_W_m[2] == 0.0 and t.v_W_m_s == (0.0, 0.0, 0.0)
    frozen = t
    t = run(plant, hover_speeds(AF), 100)
    assert t.p_W_m == frozen.p_W_m and t.q_WB == frozen.q_WB and t.crashed
    assert t.rotor_speed_rad_s == (0.0,) * 6


@pytest.mark.parametrize("model", MODELS)
def test_tilting_past_90_degrees_is_a_crash(model):
    plant = make_plant(model, AF)
    plant.reset(p_W_m=(0, 0, -50.0), rotor_speed_rad_s=hover_speeds(AF), omega_B_rad_s=(6.0, 0.0, 0.0))
    t = run(plant, hover_speeds(AF), 600)
    assert t.crashed and "past 90 degrees" in t.crash_reason


def test_mass_and_inertia_scale_and_losses_validation():
    w = hover_speeds(AF)
    plant = make_plant("rigid", AF)
    plant.reset(p_W_m=(0, 0, -10), rotor_speed_rad_s=w)
    plant.set_mass_inertia_scale(1.2, 1.2)
    assert plant.truth().a_W_m_s2[2] == pytest.approx(G * (1 - 1 / 1.2), rel=1e-12)
    for bad in ((7, 0.5), (0, 0.5), (True, 0.5), (1.0, 0.5), (1, 2.0), (1, -0.1), (1, float("nan"))):
        with pytest.raises(ValueError):
            plant.set_loss(*bad)
    assert plant.losses() == (0.0,) * 6
    plant.set_loss(2, 0.95)
    assert plant.losses() == (0.0, 0.95, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError):
        plant.set_mass_inertia_scale(0.0, 1.0)
    with pytest.raises(ValueError):
        make_plant("bogus", AF)


@pytest.mark.parametrize("model", ["rigid", "paper"])
def test_the_plants_airframe_must_state_the_physical_spin(model):
    from mqshared.airframe import SPIN_SIGN_EQ2
    eq2 = dataclasses.replace(AF, rotors=dataclasses.replace(AF.rotors, spin_sign=SPIN_SIGN_EQ2))
    with pytest.raises(ValueError, match="physical"):
        make_plant(model, eq2)


TASK1_BETA = (0.95, 0.95, 0.0, 0.0, 0.5, 0.0)


def test_box1_literal_is_the_lost_column_without_w_squared():
    """The paper's Box 1 as written: beta_i x rotor i's coefficients, no W^2 (1e-6 N): invisible."""
    from sim.physics.rotors import RotorModel
    rotors = RotorModel(AF, SPIN_SIGN_PHYSICAL, "box1_literal")
    rotors.set_losses(TASK1_BETA, (1e6,) * 6)            # frozen speeds play no part here
    kt, kd = AF.rotors.thrust_coeff_n_s2, AF.rotors.drag_torque_coeff_n_m_s2
    l_kt = AF.arm_length_m * kt[0]
    assert rotors.bias == pytest.approx((0.95 * kt[0] * 2 + 0.5 * kt[4], l_kt * 0.95, -l_kt * 0.95,
                                         -0.95 * kd[0] + 0.95 * kd[1] + 0.5 * kd[4]), rel=1e-12)
    assert rotors.rows == effectiveness_matrix(AF)          # the rotors themselves stay healthy
    assert abs(rotors.bias[0]) < 1e-5 and max(abs(b) for b in rotors.bias[1:]) < 1e-6


def test_hover_bias_freezes_each_rotors_w_squared_when_its_loss_is_set():
    plant = make_plant("rigid", AF, fault_model="hover_bias")
    w = (400.0, 410.0, 420.0, 430.0, 1200.0, 1210.0)
    plant.reset(p_W_m=(0.0, 0.0, -3.0), rotor_speed_rad_s=w)
    for motor, beta in ((1, 0.95), (2, 0.95), (5, 0.5)):
        plant.set_loss(motor, beta)
    lost = np.array(effectiveness_matrix(AF, tuple(1.0 - b for b in TASK1_BETA)))
    assert np.allclose(plant._rotors.bias, lost @ (np.array(w) ** 2), rtol=1e-12)
    assert plant._rotors.bias[0] > 5.0                      # the lost share of the thrust, in N


@pytest.mark.parametrize("fault_model", ["rotor", "box1_literal", "hover_bias"])
def test_fault_models_agree_when_healthy(fault_model):
    plant = make_plant("rigid", AF, fault_model=fault_model)
    ref = make_plant("rigid", AF)
    for p in (plant, ref):
        p.reset(p_W_m=(0.0, 0.0, -3.0), rotor_speed_rad_s=(400.0,) * 4 + (1200.0,) * 2)
        for _ in range(50):
            p.step((420.0,) * 4 + (1210.0,) * 2)
    assert plant.truth() == ref.truth()


def test_an_unknown_fault_model_is_refused():
    with pytest.raises(ValueError, match="fault model"):
        make_plant("rigid", AF, fault_model="box2")
