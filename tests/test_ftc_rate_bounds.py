"""Direction-dependent rate bounds of active FTC (autopilot/fault_manager.py rate_bounds, AT2FBC.set_rate_bounds):
the rate that only a lost rotor's weak torque can brake is bounded tighter than the one the strong side brakes."""
import dataclasses

import pytest

from autopilot.control import make_controller
from autopilot.fault_manager import FaultManager, FaultStatus, FtcState
from autopilot.fdi.decision import RotorHealth
from autopilot.fdi.effectiveness import EffectivenessEstimate
from autopilot.settings import load_gains
from autopilot.topics import Reference, StateEstimate
from conftest import ROOT
from mqshared.airframe import load_airframe
from mqshared.rotations import quat_from_euler

NOMINAL = load_airframe(ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
H, L = RotorHealth.HEALTHY, RotorHealth.LOST


def _status(gain_set, health):
    est = EffectivenessEstimate(0, (1.0,) * 6, (0.01,) * 6, 1.0, True)
    return FaultStatus(est, tuple(health), FtcState.FAULT, gain_set, (1.0,) * 6, (), False)


@pytest.mark.parametrize("health, bounds", [
    ((L, L, H, H, H, H), (-0.17, 0.12, -0.12, 0.17)),      # Task 1: no nose-down, no right roll of its own
    ((H, H, L, L, H, H), (-0.12, 0.17, -0.17, 0.12)),
    ((L, H, H, H, L, H), (-0.17, 0.17, -0.12, 0.17)),      # a coaxial loss changes no rate bound
])
def test_the_weakly_braked_side_gets_the_recovered_bound(health, bounds):
    fm = FaultManager(NOMINAL, 0.004, active=True)
    assert fm.rate_bounds(0.12) is None                    # nothing decided yet
    fm.status = _status("recovered", health)
    assert fm.rate_bounds(0.12) == pytest.approx(bounds)
    for other in ("fault", "severe", "healthy"):           # only the recovered gains fly them
        fm.status = _status(other, health)
        assert fm.rate_bounds(0.12) is None


def _pitch_torque(ctl, e_x_m):
    """U3 for a hover displaced e_x_m north of the reference (the implicit rate setpoint saturates)."""
    est = StateEstimate(0, (e_x_m, 0.0, -3.0), (0.0, 0.0, 0.0), quat_from_euler(0.0, 0.0, 0.0),
                        (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    ref = Reference(0, (0.0, 0.0, -3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)
    return ctl.update(0.0, 0.004, est, ref).pitch_nm


def _static(rate_max):
    g = dataclasses.replace(load_gains("at2fbc"), gamma_theta=0.0, gamma_k=0.0, k2_init=0.0, rate_max=rate_max)
    return make_controller("at2fbc", NOMINAL, g)


def test_at2fbc_clips_each_rate_side_at_its_own_bound():
    # north of the reference the setpoint asks a nose-up (positive) pitch rate, south a nose-down one
    for e in (2.0, -2.0):
        sym_12, sym_17 = _pitch_torque(_static(0.12), e), _pitch_torque(_static(0.17), e)
        assert sym_12 != sym_17
        ctl = _static(0.17)
        ctl.set_rate_bounds((-0.17, 0.12, -0.17, 0.17))  # positive pitch rates bounded at 0.12
        assert _pitch_torque(ctl, e) == (sym_12 if e > 0 else sym_17)
        ctl.set_rate_bounds(None)                         # back to +-rate_max, to the bit
        assert _pitch_torque(ctl, e) == sym_17
