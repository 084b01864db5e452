"""One handle for everything the vehicle answers on the ground link.

Owns: composing the parameter, command, mission, telemetry and (file-less) FTP
services of the autopilot component with one shared STATUSTEXT builder, registering the
handlers that belong to the link itself (SET_MESSAGE_INTERVAL, REQUEST_MESSAGE,
REQUEST_AUTOPILOT_CAPABILITIES, DO_SET_MISSION_CURRENT), answering PING
requests (MAVSDK sends one every 5 s), dispatching each
vehicle-bound message (the router's ``to_vehicle``) to its service, and noting
when a ground station's HEARTBEAT was last seen (wall time, for the GCS-lost
failsafe the commander owns). The flight commands (arm, takeoff, land, RTL,
mission start, modes, speed) are registered by the wiring on ``commands``.

Must not: open sockets, read clocks or print.
"""
from __future__ import annotations

from autopilot.link.commands import CommandService
from autopilot.link.ftp import FtpService
from autopilot.link.missions import MissionServer
from mqshared.statustext import StatusText
from autopilot.link.streams import TelemetryService
from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SYSTEM_ID, mavlink
from mqshared.param_protocol import ParamService
from mqshared.params import ParamStore


class GcsServices:
    """The autopilot component's MAVLink services behind handle / poll / tick."""

    def __init__(self, params: ParamStore, *, system_id: int = SYSTEM_ID,
                 component_id: int = AUTOPILOT_COMPONENT, missions: MissionServer | None = None,
                 telemetry: TelemetryService | None = None):
        self.statustext = StatusText()
        self.params = ParamService(params, system_id, component_id)
        self.commands = CommandService(system_id, component_id, self.statustext)
        self.missions = missions or MissionServer(system_id, component_id, statustext=self.statustext)
        self.telemetry = telemetry or TelemetryService()
        self.ftp = FtpService(system_id, component_id)
        reg = self.commands.register
        reg(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, self.telemetry.handle_set_message_interval)
        reg(mavlink.MAV_CMD_REQUEST_MESSAGE, self.telemetry.handle_request_message)
        reg(mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, self.telemetry.handle_request_capabilities)
        reg(mavlink.MAV_CMD_DO_SET_MISSION_CURRENT, self.missions.handle_set_current_command)

    def handle(self, msg, now_wall_s: float) -> list:
        """Messages to send back for one message the router gave to the vehicle."""
        if msg.get_msgId() == mavlink.MAVLINK_MSG_ID_HEARTBEAT:     # liveness: Commander.gcs_message
            return []
        if msg.get_msgId() == mavlink.MAVLINK_MSG_ID_PING:
            # common.xml PING: target 0/0 is a request; the reply keeps time_usec and seq
            # and is addressed to the requester. A reply to someone else's ping is not ours.
            if msg.target_system or msg.target_component:
                return []
            return [mavlink.MAVLink_ping_message(msg.time_usec, msg.seq, msg.get_srcSystem(),
                                                 msg.get_srcComponent())]
        if self.params.handles(msg):
            reply = self.params.handle(msg)
            out = list(reply.messages)
            # A broadcast PARAM_SET for another component's parameter (e.g. SIM_*)
            # is not ours to complain about; a refused write of ours is.
            if reply.refusal is not None and msg.get_msgId() == mavlink.MAVLINK_MSG_ID_PARAM_SET and (
                    reply.messages or msg.target_component == self.params.component_id):
                out += self.statustext.build(reply.refusal, mavlink.MAV_SEVERITY_WARNING)
            return out
        if self.commands.handles(msg):
            return self.commands.handle(msg)
        if self.missions.handles(msg):
            return self.missions.handle(msg, now_wall_s)
        if self.ftp.handles(msg):
            return self.ftp.handle(msg)
        return []

    def poll(self, now_wall_s: float) -> list:
        """Protocol timeouts (mission upload re-requests); call every loop."""
        return self.missions.poll(now_wall_s)

    def tick(self, snapshot) -> list:
        """Telemetry due at the snapshot's sim time; call once per control step."""
        return self.telemetry.tick(snapshot)

    def text(self, text: str, severity: int = mavlink.MAV_SEVERITY_INFO) -> list:
        """STATUSTEXT messages for a line the vehicle wants to tell the ground."""
        return self.statustext.build(text, severity)
