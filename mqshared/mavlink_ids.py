"""MAVLink identities and default endpoints of the SITL pair (DESIGN 2).

Owns: which pymavlink dialect the three programs speak, the system and component
ids, and the default loopback ports. Everything here must agree on both ends of
a link, which is why it lives in the shared package.

The dialect is pymavlink's generated ``development`` module: it is ``common``
plus the messages still being standardised, among them AVAILABLE_MODES and
CURRENT_MODE (the standard-modes microservice), which ``common`` in pymavlink
2.4.x does not carry yet. Every common message has the same id and CRC in both.
"""
from __future__ import annotations

from pymavlink.dialects.v20 import development as mavlink

SYSTEM_ID = 1
AUTOPILOT_COMPONENT = mavlink.MAV_COMP_ID_AUTOPILOT1
# The sim is its own component of system 1. MAVLink reserves no id for a
# simulator; USER1 ("for user use") keeps it clear of every named peripheral.
SIM_COMPONENT = mavlink.MAV_COMP_ID_USER1
GCS_SYSTEM_ID = 255
GCS_COMPONENT = mavlink.MAV_COMP_ID_MISSIONPLANNER

MAVLINK_VERSION = 3        # HEARTBEAT.mavlink_version: common.xml <version>
ARM_FORCE_MAGIC = 21196    # MAV_CMD_COMPONENT_ARM_DISARM param2: force arm/disarm (common.xml)

LOOPBACK = "127.0.0.1"
HIL_PORT = 4560          # the sim listens here (PX4 convention)
GCS_PORT = 14550         # the autopilot sends telemetry here (QGC/MAVProxy default)
AUTOPILOT_GCS_PORT = 14580  # the autopilot listens for ground tools here


def parse_endpoint(text: str, default_host: str = LOOPBACK, listen: bool = False) -> tuple[str, int]:
    """Parse ``HOST:PORT`` or ``PORT``; raise ValueError with a one-line reason.
    ``listen``: an address to bind, where port 0 means any free port (the bound one is reported)."""
    host, sep, port = text.rpartition(":")
    if not sep:
        host, port = default_host, text
    try:
        number = int(port)
    except ValueError:
        raise ValueError(f"{text!r}: expected HOST:PORT") from None
    if not (0 if listen else 1) <= number < 65536:
        raise ValueError(f"{text!r}: port must be {0 if listen else 1}..65535" + (" (0: any free port)" if listen else ""))
    return host or default_host, number
