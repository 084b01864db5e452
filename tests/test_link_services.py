"""The composed ground-link services: a scripted MAVSDK-like session end to end, no sockets."""
import math

from autopilot.link.modes import mode_from_command
from autopilot.link.router import Router
from autopilot.link.services import GcsServices
from autopilot.link.snapshot import VehicleSnapshot
from autopilot.topics import FlightMode
from mqshared.mavlink_ids import mavlink
from mqshared.params import ParamSpec, ParamStore
from test_link_wire import types, wire, wire_all

MAVSDK = (245, 190)
NAN = math.nan


def session():
    svc = GcsServices(ParamStore([ParamSpec("AT_C1", 2.0, 0.1, 10.0)]))
    state = {"mode": FlightMode.HOLD, "armed": False}

    def arm(req):
        state["armed"] = req.param(1) == 1.0
        return mavlink.MAV_RESULT_ACCEPTED, None

    def set_mode(req):
        d = mode_from_command(req.command, req.params)
        if d.mode is None:
            return d.result, d.reason
        state["mode"] = d.mode
        return mavlink.MAV_RESULT_ACCEPTED, None

    svc.commands.register(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, arm)
    svc.commands.register(mavlink.MAV_CMD_DO_SET_MODE, set_mode)
    return svc, state, Router()


def send(svc, router, msg, now=0.0, src=MAVSDK):
    got = wire(msg, src)
    assert router.from_gcs(got).to_vehicle
    return wire_all(svc.handle(got, now))


def test_mavsdk_like_session():
    svc, state, router = session()
    hb = mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3)
    assert send(svc, router, hb, now=12.5) == []
    out = send(svc, router, mavlink.MAVLink_command_long_message(
        1, 1, mavlink.MAV_CMD_REQUEST_MESSAGE, 0, mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0, 0, 0, 0))
    assert types(out) == ["COMMAND_ACK", "AUTOPILOT_VERSION"]
    assert out[1].capabilities & mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    out = send(svc, router, mavlink.MAVLink_mission_count_message(1, 1, 1, 0))
    assert types(out) == ["MISSION_REQUEST_INT"]
    item = mavlink.MAVLink_mission_item_int_message(1, 1, 0, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                                                    mavlink.MAV_CMD_NAV_TAKEOFF, 0, 1, 0, 0, 0, NAN,
                                                    357058000, 45419000, 3.0, 0)
    assert send(svc, router, item)[0].type == mavlink.MAV_MISSION_ACCEPTED
    out = send(svc, router, mavlink.MAVLink_command_long_message(
        1, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0))
    assert out[0].result == mavlink.MAV_RESULT_ACCEPTED and state["armed"]
    out = send(svc, router, mavlink.MAVLink_command_long_message(
        1, 1, mavlink.MAV_CMD_DO_SET_MODE, 0, 129, 4, 4, NAN, NAN, NAN, NAN))
    assert out[0].result == mavlink.MAV_RESULT_ACCEPTED and state["mode"] is FlightMode.MISSION
    snap = VehicleSnapshot(time_usec=0, mode=state["mode"], armed=state["armed"],
                           mission_total=len(svc.missions.mission), mission_state=svc.missions.mission_state)
    hb_out = [m for m in wire_all(svc.tick(snap)) if m.get_type() == "HEARTBEAT"][0]
    assert hb_out.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED and hb_out.custom_mode == (4 << 16) | (4 << 24)


def test_param_refusal_texts():
    svc, _, router = session()
    out = send(svc, router, mavlink.MAVLink_param_set_message(1, 1, b"AT_C1", 99.0, 9))
    assert types(out) == ["PARAM_VALUE", "STATUSTEXT"] and out[0].param_value == 2.0
    out = send(svc, router, mavlink.MAVLink_param_set_message(1, 0, b"SIM_MOT1_LOSS", 1.0, 9))
    assert out == []                                 # broadcast write of the sim's parameter: not ours
    out = send(svc, router, mavlink.MAVLink_param_set_message(1, 1, b"NOPE", 1.0, 9))
    assert types(out) == ["STATUSTEXT"] and "no such parameter" in out[0].text
