"""Commander in closed loop with an ideal vehicle: missions, landing, auto-disarm, failsafes."""
import math

import pytest

from autopilot.commander import Commander, EventKind, MissionState, Severity
from autopilot.mission.items import MissionItem
from autopilot.navigation import FlightParams
from autopilot.navigation import mavcodes as mc
from autopilot.topics import FlightMode, LandedState, StateEstimate
from mqshared.geo import GeoOrigin
from mqshared.rotations import quat_from_euler

ORIGIN = GeoOrigin(47.397742, 8.545594, 488.0)
HOVER_N = 2.45 * 9.81
DT = 0.004
NAN = math.nan


def local(seq, command, x_m=0.0, y_m=0.0, alt_m=0.0, p1=0.0, p2=0.0, p4=NAN, frame=mc.MAV_FRAME_LOCAL_NED):
    return MissionItem(seq, frame, command, 0, 1, p1, p2, 0.0, p4, round(x_m * 1e4), round(y_m * 1e4), -alt_m)


def task1():
    ground, spd = mc.SPEED_TYPE_GROUNDSPEED, mc.MAV_CMD_DO_CHANGE_SPEED
    items = [local(0, spd, p1=mc.SPEED_TYPE_CLIMB_SPEED, p2=0.6, frame=2),
             local(1, mc.MAV_CMD_NAV_TAKEOFF, alt_m=3.0, p4=math.degrees(0.2))]
    for corner, v in zip([(4, 0), (4, 3), (0, 3), (0, 0)], (0.8, 0.6, 0.8, 0.6)):
        items.append(local(len(items), spd, p1=ground, p2=v, frame=2))
        items.append(local(len(items), mc.MAV_CMD_NAV_WAYPOINT, *corner, 3.0, p1=5.0 if corner == (0, 0) else 0.0))
    return items


class Vehicle:
    """Follows the reference exactly one tick late; the ground (z = 0) stops it and then
    its thrust falls to half of hover. Disarmed or idle it has no thrust and falls."""

    def __init__(self, commander, p=(0.0, 0.0, 0.0), t_s=0.0):
        self.c, self.p, self.v, self.t, self.thrust = commander, p, (0.0, 0.0, 0.0), t_s, 0.0
        self.events, self.outputs = [], []
        self.wall = 1000.0

    def estimate(self):
        return StateEstimate(round(self.t * 1e6), self.p, self.v, quat_from_euler(0, 0, 0.0),
                             (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), True)

    def step(self):
        out = self.c.update(self.t, self.estimate(), self.thrust, self.wall)
        self.events.extend(out.events)
        self.outputs.append((self.t, out))
        if out.armed and not out.idle:
            ref = out.reference
            on_ground = ref.p_W_m[2] >= 0.0
            self.p = (*ref.p_W_m[:2], min(ref.p_W_m[2], 0.0))
            self.v = (0.0, 0.0, 0.0) if on_ground else ref.v_W_m_s
            self.thrust = 0.5 * HOVER_N if on_ground else HOVER_N
        else:
            vz = self.v[2] + 9.81 * DT if self.p[2] < 0.0 else 0.0
            self.p = (self.p[0], self.p[1], min(self.p[2] + vz * DT, 0.0))
            self.v = (0.0, 0.0, vz if self.p[2] < 0.0 else 0.0)
            self.thrust = 0.0
        self.t += DT
        self.wall += DT
        return out

    def run(self, seconds):
        out = None
        for _ in range(round(seconds / DT)):
            out = self.step()
        return out

    def kinds(self, kind):
        return [e for e in self.events if e.kind is kind]


def flying(params=FlightParams(), mission=None):
    c = Commander(params, ORIGIN, HOVER_N)
    c.set_hil_connected(True)
    if mission is not None:
        assert c.set_mission(mission).ok
    veh = Vehicle(c)
    veh.step()
    return c, veh


def test_arming_in_mission_flies_task1_exactly_and_reports_every_item():
    c, veh = flying(mission=task1())
    c.set_mode(FlightMode.MISSION)
    t0 = veh.t - DT                                  # the plan starts at the last update's time
    assert c.arm().ok
    worst = 0.0
    for _ in range(round(31.0 / DT)):
        out = veh.step()
        t = out.reference.time_usec * 1e-6 - t0
        x = 4 * min(max(t - 5, 0), 5) / 5 - 4 * min(max(t - 15, 0), 5) / 5
        y = 3 * min(max(t - 10, 0), 5) / 5 - 3 * min(max(t - 20, 0), 5) / 5
        z = -3 * min(max(t, 0), 5) / 5
        worst = max(worst, max(abs(a - b) for a, b in zip(out.reference.p_W_m, (x, y, z))))
    assert worst < 1e-6                               # time_usec rounding: 1e-6 s x 0.8 m/s
    reached = [e.seq for e in veh.kinds(EventKind.ITEM_REACHED)]
    assert reached == list(range(10))
    done = veh.kinds(EventKind.MISSION_DONE)
    assert len(done) == 1 and done[0].t_s - t0 == pytest.approx(30.0, abs=2 * DT)
    assert out.mission_state is MissionState.COMPLETE and out.armed and out.mode is FlightMode.MISSION
    assert out.reference.p_W_m == pytest.approx((0.0, 0.0, -3.0)) and out.reference.yaw_rad == pytest.approx(0.2)
    states = [e.text for e in veh.kinds(EventKind.LANDED_STATE)]
    assert states == ["Taking off", "Takeoff complete: in the air"]


def test_mission_start_while_armed_on_the_ground_takes_off():
    c, veh = flying(mission=task1())
    c.arm()
    assert veh.step().idle
    assert c.mission_start().ok
    out = veh.run(1.0)
    assert not out.idle and out.landed_state is LandedState.IN_AIR and out.mode is FlightMode.MISSION
    assert out.reference.p_W_m[2] == pytest.approx(-0.6, abs=0.01)


def test_land_touchdown_idles_then_auto_disarms_after_the_delay():
    params = FlightParams(land_trigger_time_s=1.0, disarm_after_land_s=2.0, land_speed_m_s=0.5)
    c, veh = flying(params)
    c.arm()
    c.takeoff(2.0)
    out = veh.run(4.0)
    assert out.landed_state is LandedState.IN_AIR and out.mode is FlightMode.TAKEOFF
    assert c.disarm().outcome.name == "DENIED"
    assert c.land().ok
    assert veh.run(2.0).landed_state is LandedState.LANDING
    t_ground = veh.t + 2.0                            # 2 of the 4 s from z = -2 m to the ground
    veh.run(2.5)                                      # at the ground, reference still sinking
    out = veh.run(1.0)                                # trigger time passes
    assert out.landed_state is LandedState.ON_GROUND and out.idle and out.armed
    touchdown = [e for e in veh.kinds(EventKind.LANDED_STATE) if e.text.startswith("Touchdown")]
    assert touchdown[0].t_s == pytest.approx(t_ground + 1.0, abs=0.02)
    out = veh.run(2.0)
    disarmed = veh.kinds(EventKind.DISARMED)
    assert len(disarmed) == 1 and disarmed[0].text == "Disarmed: landed"
    assert disarmed[0].t_s - touchdown[0].t_s == pytest.approx(2.0, abs=0.01)
    assert not out.armed and out.mode is FlightMode.HOLD


def test_mission_ending_with_land_disarms_and_a_new_arm_flies_it_again():
    mission = [local(0, mc.MAV_CMD_NAV_TAKEOFF, alt_m=1.0), local(1, mc.MAV_CMD_NAV_WAYPOINT, 1.0, 0.0, 1.0),
               local(2, mc.MAV_CMD_NAV_LAND)]
    c, veh = flying(mission=mission)
    c.set_mode(FlightMode.MISSION)
    c.arm()
    out = veh.run(15.0)
    assert not out.armed and out.mission_state is MissionState.COMPLETE
    assert [e.seq for e in veh.kinds(EventKind.ITEM_REACHED)] == [0, 1, 2]
    assert veh.p == pytest.approx((1.0, 0.0, 0.0))
    c.set_mode(FlightMode.MISSION)
    c.arm()
    veh.run(0.5)
    assert c.mission_current == 0 and c.landed_state is LandedState.IN_AIR


def test_rtl_returns_home_and_lands():
    c, veh = flying(FlightParams(rtl_return_alt_m=4.0, cruise_speed_m_s=2.0))
    c.arm()
    c.takeoff(2.0)
    veh.run(3.0)
    veh.p = (6.0, 8.0, -2.0)            # blown away: RTL starts from where the vehicle is
    assert c.rtl().ok
    out = veh.run(40.0)
    assert not out.armed and veh.p == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    assert max(-o.reference.p_W_m[2] for _, o in veh.outputs if o.mode is FlightMode.RTL) == pytest.approx(4.0)


def test_hold_pauses_the_mission_and_mission_mode_resumes_it():
    c, veh = flying(mission=task1())
    c.set_mode(FlightMode.MISSION)
    c.arm()
    veh.run(12.0)                                      # on the y leg (seq 5)
    assert c.set_mode(FlightMode.HOLD).ok
    out = veh.run(3.0)
    held = out.reference.p_W_m
    assert out.mission_state is MissionState.PAUSED and out.reference.v_W_m_s == (0.0, 0.0, 0.0)
    assert held == pytest.approx((4.0, 1.2, -3.0), abs=0.01)
    c.set_mode(FlightMode.MISSION)
    out = veh.run(0.5)
    assert out.mission_current == 5 and out.reference.v_W_m_s == pytest.approx((0.0, 0.6, 0.0))


def test_set_mission_current_in_flight_jumps_and_uploads_are_refused_meanwhile():
    c, veh = flying(mission=task1())
    c.set_mode(FlightMode.MISSION)
    c.arm()
    veh.run(6.0)
    assert c.set_mission(task1()).outcome.name == "TEMPORARILY_REJECTED"
    assert c.set_mission_current(9).ok
    out = veh.run(0.1)
    assert out.mission_current == 9 and out.reference.v_W_m_s[1] == 0.0 and out.reference.v_W_m_s[0] < 0.0


def test_commanded_speed_change_in_flight():
    c, veh = flying(FlightParams(cruise_speed_m_s=1.0))
    c.arm()
    c.takeoff(2.0)
    veh.run(3.0)
    c.rtl()
    assert c.change_speed(mc.SPEED_TYPE_CLIMB_SPEED, 0.5).ok
    out = veh.run(1.0)
    assert out.reference.v_W_m_s == pytest.approx((0.0, 0.0, -0.5))


def test_hil_loss_ends_the_flight_and_the_return_reports_it():
    c, veh = flying()
    c.arm()
    c.takeoff(3.0)
    veh.run(5.0)
    c.set_hil_connected(False)
    assert not c.armed and c.mode is FlightMode.HOLD
    assert c.arm().reason == "no sensor data: HIL link down"
    out = veh.step()
    critical = [e for e in out.events if e.severity is Severity.CRITICAL]
    assert critical and "HIL link lost" in critical[0].text and critical[0].kind is EventKind.DISARMED
    out = veh.run(2.0)                                 # it falls, then lies on the ground
    assert out.landed_state is LandedState.ON_GROUND
    c.set_hil_connected(True)
    back = veh.step().events
    assert [e.severity for e in back] == [Severity.WARNING] and "disarmed" in back[0].text


def airborne(params):
    c, veh = flying(params)
    c.gcs_message(veh.wall)
    c.arm()
    c.takeoff(2.0)
    veh.run(4.0)
    c.gcs_message(veh.wall)
    return c, veh


@pytest.mark.parametrize("action,mode", [(0, FlightMode.TAKEOFF), (1, FlightMode.HOLD),
                                         (2, FlightMode.RTL), (3, FlightMode.LAND)])
def test_gcs_loss_in_wall_time_triggers_the_configured_action_once(action, mode):
    c, veh = airborne(FlightParams(gcs_loss_timeout_s=5.0, gcs_loss_action=action))
    start = veh.wall
    veh.run(4.9)
    assert c.mode is FlightMode.TAKEOFF
    veh.run(0.2)
    assert c.mode is mode
    lost = veh.kinds(EventKind.FAILSAFE)
    assert lost[0].text == "GCS link lost for 5 s" and veh.wall - start > 5.0
    assert len(lost) == (1 if action == 0 else 2)
    c.gcs_message(veh.wall)
    assert veh.step().events[0].text == "GCS link regained"


def test_gcs_loss_counts_wall_time_not_sim_time():
    c, veh = airborne(FlightParams(gcs_loss_timeout_s=5.0))
    events = []
    for _ in range(round(20.0 / DT)):                  # 20 s of sim time within 0.5 s of wall time
        events += veh.c.update(veh.t, veh.estimate(), veh.thrust, veh.wall + 0.5).events
        veh.t += DT
    assert c.mode is FlightMode.TAKEOFF and not [e for e in events if e.kind is EventKind.FAILSAFE]
    events += veh.c.update(veh.t, veh.estimate(), veh.thrust, veh.wall + 5.01).events
    assert c.mode is FlightMode.RTL


def test_gcs_loss_needs_a_gcs_seen_and_the_vehicle_in_the_air():
    c, veh = flying(FlightParams(gcs_loss_timeout_s=2.0))
    c.arm()
    c.takeoff(2.0)
    veh.run(10.0)                                      # never saw a GCS: no failsafe
    assert c.mode is FlightMode.TAKEOFF and not veh.kinds(EventKind.FAILSAFE)
    c2, veh2 = flying(FlightParams(gcs_loss_timeout_s=2.0))
    c2.gcs_message(veh2.wall)
    c2.arm()
    veh2.run(5.0)                                      # armed on the ground: reported, no action
    assert c2.mode is FlightMode.HOLD and c2.armed
    assert [e.text for e in veh2.kinds(EventKind.FAILSAFE)] == ["GCS link lost for 2 s"]


def test_gcs_loss_never_replaces_land():
    c, veh = airborne(FlightParams(gcs_loss_timeout_s=2.0, gcs_loss_action=2))
    c.land()
    veh.run(2.5)
    assert c.mode is FlightMode.LAND


def test_forced_disarm_in_the_air_and_landed_detection_of_the_fall():
    c, veh = flying()
    c.arm()
    c.takeoff(2.0)
    veh.run(4.0)
    assert c.disarm(force=True).ok
    out = veh.run(0.5)
    assert out.landed_state is LandedState.IN_AIR and not out.armed
    warn = [e for e in veh.kinds(EventKind.DISARMED)]
    assert warn[0].severity is Severity.WARNING and "forced" in warn[0].text
    out = veh.run(1.5)                                 # on the ground for > trigger time
    assert out.landed_state is LandedState.ON_GROUND


class PositionLossVehicle(Vehicle):
    """The ideal vehicle whose estimate can be declared invalid (the EKF past EKF_POS_ACC_MAX)."""

    valid = True

    def estimate(self):
        e = super().estimate()
        e.valid = self.valid
        return e


def test_position_loss_in_the_air_lands_once_and_keeps_landing():
    c = Commander(FlightParams(), ORIGIN, HOVER_N)
    c.set_hil_connected(True)
    veh = PositionLossVehicle(c)
    veh.step()
    assert c.arm().ok and c.takeoff(2.0).ok
    veh.run(4.0)
    assert c.mode is FlightMode.TAKEOFF and veh.p[2] < -1.9
    veh.valid = False
    veh.run(0.1)
    assert c.mode is FlightMode.LAND
    lost = veh.kinds(EventKind.FAILSAFE)
    assert [e.text for e in lost] == ["Position estimate lost: failsafe LAND"]
    assert lost[0].severity is Severity.CRITICAL
    veh.run(1.0)
    veh.valid = True
    veh.run(0.1)
    assert c.mode is FlightMode.LAND and veh.kinds(EventKind.FAILSAFE)[-1].text == "Position estimate valid again"
    veh.run(10.0)
    assert not c.armed and veh.p[2] == 0.0


def test_position_loss_on_the_ground_does_nothing():
    c = Commander(FlightParams(), ORIGIN, HOVER_N)
    c.set_hil_connected(True)
    veh = PositionLossVehicle(c)
    veh.valid = False
    veh.run(1.0)
    assert not veh.kinds(EventKind.FAILSAFE) and c.mode is not FlightMode.LAND
