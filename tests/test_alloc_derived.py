"""Allocation's fields derived on access (autopilot/allocation): the model's numbers, exactly.

allocate() no longer builds achieved / unallocated / saturated at every step; they are
computed when read from the squared speeds it chose. These must be Eq. (3) of the
nominal model applied to those speeds, bit for bit, and the record stays immutable.
"""
import math

import numpy as np
import pytest

from autopilot.allocation import Allocator, AllocatorConfig
from conftest import ROOT as REPO_ROOT
from autopilot.topics import Wrench
from mqshared.airframe import load_airframe

AF = load_airframe(REPO_ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
R = AF.rotors
KT, KTC = R.thrust_coeff_n_s2[0], R.thrust_coeff_n_s2[4]
KD, KDC = R.drag_torque_coeff_n_m_s2[0], R.drag_torque_coeff_n_m_s2[4]
LKT = AF.arm_length_m * KT
WMAX = tuple(float(w) for w in R.speed_max_rad_s)


def wrenches(rng, count):
    weight = AF.mass_kg * AF.gravity_m_s2
    for k in range(count):
        scale = rng.choice([1e-4, 0.01, 0.1, 1.0, 10.0])          # up to far beyond saturation
        yield Wrench(float(weight * rng.uniform(-0.5, 3.0)), *(float(v) for v in rng.normal(size=3) * scale))


@pytest.mark.parametrize("mode", ["all", "peripheral", "off"])
def test_derived_fields_are_eq3_of_the_allocated_speeds(mode):
    alloc = Allocator(AF, AllocatorConfig(null_momentum=mode))
    rng = np.random.default_rng(21)
    saturated_seen = 0
    for w in wrenches(rng, 2000):
        a = alloc.allocate(w)
        x1, x2, x3, x4, x5, x6 = a.x_rad2_s2
        assert a.w_cmd_rad_s == tuple(math.sqrt(x) for x in a.x_rad2_s2)
        assert a.normalized == tuple(wc * (1.0 / wm) for wc, wm in zip(a.w_cmd_rad_s, WMAX))
        ach = Wrench(KT * (x1 + x2 + x3 + x4) + KTC * (x5 + x6), LKT * (x1 - x3), LKT * (x4 - x2),
                     KD * (x2 + x4 - x1 - x3) + KDC * (x5 - x6))
        assert a.achieved == ach and a.requested is w
        assert a.unallocated == Wrench(w.thrust_n - ach.thrust_n, w.roll_nm - ach.roll_nm,
                                       w.pitch_nm - ach.pitch_nm, w.yaw_nm - ach.yaw_nm)
        sat = tuple(x <= 0.0 or x >= wm * wm * (1.0 - 1e-9) for x, wm in zip(a.x_rad2_s2, WMAX))
        assert a.saturated == sat
        saturated_seen += any(sat)
    assert saturated_seen > 100               # the saturated branches were exercised


def test_allocation_is_immutable_and_shows_the_derived_fields():
    a = Allocator(AF).allocate(Wrench(AF.mass_kg * AF.gravity_m_s2, 0.01, 0.0, 0.0))
    with pytest.raises(AttributeError):
        a.normalized = (0.0,) * 6
    text = repr(a)
    assert text.startswith("Allocation(w_cmd_rad_s=") and "achieved=Wrench(" in text
    assert "unallocated=Wrench(" in text and "saturated=(" in text
