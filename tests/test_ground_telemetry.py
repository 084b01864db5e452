"""The ground station's live tracker (ground/telemetry.py): what it takes from the vehicle's stream."""
from ground.telemetry import Tracker
from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SYSTEM_ID, mavlink


def from_vehicle(msg):
    """``msg`` as received from the vehicle (framed by system 1, component 1, then decoded)."""
    mav = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    return mavlink.MAVLink(None).decode(bytearray(msg.pack(mav)))


def test_a_command_is_timed_when_accepted_not_when_a_heartbeat_confirms_it():
    """mq-gcs fly prints the mission start: the mode change's ACK time, not the next 1 Hz HEARTBEAT's."""
    tr = Tracker()
    for m in (mavlink.MAVLink_attitude_message(58_000, 0, 0, 0, 0, 0, 0),
              mavlink.MAVLink_command_ack_message(mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_RESULT_ACCEPTED),
              mavlink.MAVLink_command_ack_message(mavlink.MAV_CMD_NAV_LAND, mavlink.MAV_RESULT_DENIED),
              mavlink.MAVLink_attitude_message(58_996, 0, 0, 0, 0, 0, 0)):
        tr.feed(from_vehicle(m))
    assert tr.accepted_at_s == {mavlink.MAV_CMD_DO_SET_MODE: 58.0}
    assert tr.sim_time_s == 58.996
