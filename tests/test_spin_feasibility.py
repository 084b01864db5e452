"""Relaxed hover (issue 11): the spinning equilibrium, its tilt model's rank and mq-sim feasibility --relaxed."""
import numpy as np
import pytest

from mqshared.airframe import load_airframe
from mqshared.relaxed_hover import spin_trim, tilt_model
from sim.app import DEFAULT_AIRFRAME
from sim.feasibility import assess_relaxed, relaxed_report_lines, tilt_rank
from sim.physics.rotors import effectiveness_matrix

AF = load_airframe(DEFAULT_AIRFRAME)
LOST_13 = (1.0, 0.0, 1.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("losses", [LOST_13, (0.0, 1.0, 0.0, 1.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0, 0.0, 0.0)])
@pytest.mark.parametrize("r", [-10.0, 0.0, 10.0])
def test_trim_is_an_equilibrium_of_the_plants_own_effectiveness_matrix(losses, r):
    trim = spin_trim(AF, tuple(1.0 - b for b in losses), r)
    u = np.array(effectiveness_matrix(AF, losses)) @ np.array(trim.x_rad2_s2)
    weight = AF.mass_kg * AF.gravity_m_s2
    assert u == pytest.approx([weight, 0.0, 0.0, AF.angular_drag_n_m_s_rad[2] * r], abs=1e-9)
    assert all(w == 0.0 for w, b in zip(trim.w_rad_s, losses) if b == 1.0)


def test_task4_trim_at_plus_10_rad_s_is_the_issues_first_check():
    trim = spin_trim(AF, (0.0, 1.0, 0.0, 1.0, 1.0, 1.0), 10.0)
    assert trim.axes == ("pitch",)
    assert trim.w_rad_s == pytest.approx((0.0, 1060.7, 0.0, 1060.7, 1179.2, 1190.3), abs=0.1)
    assert trim.h_z_kg_m2_s == pytest.approx(-1.055, abs=1e-3)


def test_tilt_rank_is_3_without_spin_and_4_with_it():
    h = spin_trim(AF, (0.0, 1.0, 0.0, 1.0, 1.0, 1.0), 0.0).h_z_kg_m2_s
    assert tilt_rank(AF, 0.0, h, "pitch") == 3
    assert tilt_rank(AF, 10.0, h, "pitch") == 4 and tilt_rank(AF, -10.0, h, "pitch") == 4
    # At r = 0 the combination Ix p - h_z d_x only decays by the drag (-k4 p) and no input reaches it.
    a, b = tilt_model(AF, 0.0, h, "pitch")
    v = np.array([AF.inertia_kg_m2[0], 0.0, -h, 0.0, 0.0])
    assert v @ np.array(a) == pytest.approx([-AF.angular_drag_n_m_s_rad[0], 0, 0, 0, 0], abs=1e-12)
    assert v @ np.array(b) == 0.0


def test_relaxed_hover_answers_with_direction_and_the_coaxial_loss_is_infeasible():
    f = assess_relaxed(AF, LOST_13)
    assert f.feasible and f.best_sign == 1.0
    assert [p.tilt_rank for p in f.points if p.trim.spin_rate_rad_s == 0.0] == [3]
    assert assess_relaxed(AF, (0.0, 1.0, 0.0, 1.0, 0.0, 0.0)).best_sign == -1.0
    coax = assess_relaxed(AF, (0.0, 0.0, 0.0, 0.0, 1.0, 0.0))
    assert not coax.feasible and coax.spin_range_rad_s[1] < -700.0
    assert "INFEASIBLE (holding yaw needs |r| >= 739 rad/s" in relaxed_report_lines(coax)[-1]


def test_cli_relaxed_answer_changes_the_exit_status_only_when_asked(capsys):
    from sim.cli import main
    assert main(["feasibility", "--loss", "1=1,3=1"]) == 1
    assert "relaxed" not in capsys.readouterr().out
    assert main(["feasibility", "--loss", "1=1,3=1", "--relaxed"]) == 0
    out = capsys.readouterr().out
    assert "hover: INFEASIBLE (no roll torque)" in out and "relaxed hover: FEASIBLE" in out
    assert main(["feasibility", "--loss", "5=1", "--relaxed"]) == 1


def test_the_relaxed_pattern_switches_partners_off_and_refuses_what_cannot_spin():
    from mqshared.relaxed_hover import relaxed_pattern
    assert relaxed_pattern(AF, [0]) == (0.0, 1.0, 0.0, 1.0, 1.0, 1.0)        # rotor 1: 3 off too
    assert relaxed_pattern(AF, [1, 3]) == (1.0, 0.0, 1.0, 0.0, 1.0, 1.0)
    assert relaxed_pattern(AF, [0, 1]) is None        # Task 1's rotors 1 and 2 (or 0.97 each): no pair left
    assert relaxed_pattern(AF, [4]) is None and relaxed_pattern(AF, []) is None
