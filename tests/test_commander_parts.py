"""The commander's pure parts on their own: land detector, GCS-loss failsafe, arming checks."""
import pytest

from autopilot.commander_arming import arm_refusal, disarm_refusal, mode_refusal
from autopilot.commander_failsafe import GcsWatch, dll_target
from autopilot.commander_landing import LandDetector
from autopilot.navigation import FlightParams
from autopilot.topics import FlightMode, LandedState
from test_commander_arming import HOVER_N, estimate

P = FlightParams()


def step(det, t, alt=0.0, vz=0.0, thrust=0.0, armed=True, fly=False, descending=False):
    return det.update(t, estimate(p=(0.0, 0.0, -alt), v=(0.0, 0.0, vz)), thrust, armed, fly, descending)


def test_land_detector_takeoff_climb_landing_touchdown():
    det = LandDetector(P, HOVER_N)
    assert step(det, 0.0) is None and det.state is LandedState.ON_GROUND
    assert step(det, 0.1, fly=True) == (LandedState.TAKEOFF, "Taking off")
    assert step(det, 0.2, alt=P.takeoff_clear_alt_m / 2, thrust=HOVER_N, fly=True) is None
    assert step(det, 0.3, alt=P.takeoff_clear_alt_m + 0.1, thrust=HOVER_N, fly=True)[0] is LandedState.IN_AIR
    assert step(det, 0.4, alt=2.0, thrust=HOVER_N, descending=True) == (LandedState.LANDING, "Landing")
    t = 1.0
    assert step(det, t, thrust=0.0, descending=True) is None                   # touchdown must hold the trigger time
    change = step(det, t + P.land_trigger_time_s, thrust=0.0, descending=True)
    assert change == (LandedState.ON_GROUND, "Touchdown: on the ground") and not det.in_air


def test_land_detector_needs_low_thrust_and_low_speed():
    det = LandDetector(P, HOVER_N)
    step(det, 0.0, fly=True)
    for t in (1.0, 1.0 + 2 * P.land_trigger_time_s):
        assert step(det, t, vz=2 * P.land_max_vz_m_s, thrust=0.0) is None
        assert step(det, t, thrust=HOVER_N) is None
    assert det.state is LandedState.TAKEOFF


@pytest.mark.parametrize("action, mode, target", [
    (0, FlightMode.MISSION, None), (1, FlightMode.MISSION, FlightMode.HOLD),
    (2, FlightMode.MISSION, FlightMode.RTL), (3, FlightMode.MISSION, FlightMode.LAND),
    (1, FlightMode.LAND, None), (2, FlightMode.LAND, None), (1, FlightMode.RTL, None),
    (3, FlightMode.RTL, FlightMode.LAND), (1, FlightMode.HOLD, None),
])
def test_dll_action_never_replaces_land_and_rtl_only_with_land(action, mode, target):
    assert dll_target(action, mode) is target


def test_gcs_watch_loses_once_acts_once_and_regains():
    w = GcsWatch()
    assert not w.update(100.0, 5.0) and not w.take_action()   # no GCS seen yet
    w.heard(100.0)
    assert not w.update(105.0, 5.0) and w.update(105.1, 5.0) and not w.update(106.0, 5.0)
    assert w.lost and w.take_action() and not w.take_action()
    assert w.heard(107.0) and not w.lost and not w.heard(107.5)
    assert w.update(113.0, 5.0) and w.take_action()           # a new loss acts again


def test_arming_and_mode_checks_read_the_table():
    ok = dict(hil=True, estimate_valid=True, flyable=False, in_air=False, force=False)
    assert arm_refusal(FlightMode.HOLD, **ok) is None
    assert arm_refusal(FlightMode.MISSION, **ok) == "no mission loaded"
    assert arm_refusal(FlightMode.RTL, **ok) == "cannot arm in RTL: select HOLD, TAKEOFF or MISSION"
    assert "HIL link down" in arm_refusal(FlightMode.HOLD, **dict(ok, hil=False))
    assert "needs force" in arm_refusal(FlightMode.HOLD, **dict(ok, in_air=True))
    assert arm_refusal(FlightMode.HOLD, **dict(ok, in_air=True, force=True)) is None
    assert disarm_refusal(in_air=True, force=False) and disarm_refusal(in_air=True, force=True) is None
    assert mode_refusal(FlightMode.RTL, flyable=False, armed=True, in_air=False) == "on the ground: RTL refused"
    assert mode_refusal(FlightMode.RTL, flyable=False, armed=False, in_air=False) is None
