"""Mission files <-> MISSION_ITEM_INT fields: our YAML path format and QGC WPL 110.

Owns: the YAML path format (configs/missions/README.md documents it) turned into
mqshared's MissionItem records, reading and writing QGC WPL 110 text (what QGroundControl and MAVProxy read and write), and converting
home-relative local items to global ones for export.

Encodings (mavlink-devguide services/mission.md, MISSION_ITEM_INT):
- global frames: x/y = latitude/longitude degE7, z metres (relative to home for
  the *_RELATIVE_ALT frames);
- MAV_FRAME_LOCAL_NED: x/y = metres north/east x 1e4, z metres down;
- WPL text carries the float form: degrees for global frames, metres for local
  ones, and the non-INT frame numbers (MAV_FRAME_GLOBAL_RELATIVE_ALT = 3), as
  QGroundControl and MAVProxy write them.

Every number is checked at load (ConfigError naming file and line): x, y, z
finite and inside what MISSION_ITEM_INT carries (int32 x/y, float32 z; latitude
and longitude in range); params finite or NaN (MAVLink's "unset", e.g. yaw);
seq, current, frame, command and autocontinue whole numbers in their field's range.

The home marker rule: a WPL file's line 0 is the home position in the ArduPilot
convention. When reading, line 0 is taken as the home marker, and dropped from
the items, iff it is seq 0, NAV_WAYPOINT, in MAV_FRAME_GLOBAL (absolute
altitude). The items that follow are renumbered from 0.

Must not: talk to a vehicle.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from mqshared.geo import GeoOrigin
from mqshared.mission_item import MissionItem
from mqshared.mavlink_ids import mavlink
from mqshared.strict_yaml import ConfigError, build, parse_text, quote, read_text

WPL_HEADER = "QGC WPL 110"

# WPL (float) frames and their MISSION_ITEM_INT equivalents.
_GLOBAL_TO_INT = {
    mavlink.MAV_FRAME_GLOBAL: mavlink.MAV_FRAME_GLOBAL_INT,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT: mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT: mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
}
_INT_TO_GLOBAL = {v: k for k, v in _GLOBAL_TO_INT.items()}
_GLOBAL_INT_FRAMES = set(_INT_TO_GLOBAL)
_LOCAL_FRAMES = {
    mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_LOCAL_OFFSET_NED,
    mavlink.MAV_FRAME_BODY_NED, mavlink.MAV_FRAME_BODY_OFFSET_NED,
}
_LOCAL_SCALE = 1e4   # MISSION_ITEM_INT local x/y: metres x 1e4
_DEG_SCALE = 1e7     # MISSION_ITEM_INT global x/y: degE7


# ---- the YAML path format -------------------------------------------------------------

# Bounds keep every value inside what MISSION_ITEM_INT carries (x/y int32 of metres x 1e4,
# float32 params) and inside what a small multirotor mission can mean.
_HORIZONTAL = {"min": -100_000.0, "max": 100_000.0}      # m from home
_ALTITUDE = {"min": 0.0, "max": 10_000.0}                # m above home
_SPEED = {"min": 0.01, "max": 100.0}                     # m/s
_YAW = {"min": -360.0, "max": 360.0}                     # deg


@dataclass(frozen=True)
class Takeoff:
    alt_m: float = field(metadata={**_ALTITUDE, "min": 0.1})
    climb_speed_m_s: float | None = field(default=None, metadata=_SPEED)
    yaw_deg: float | None = field(default=None, metadata=_YAW)


@dataclass(frozen=True)
class Waypoint:
    north_m: float = field(metadata=_HORIZONTAL)
    east_m: float = field(metadata=_HORIZONTAL)
    alt_m: float = field(metadata=_ALTITUDE)
    speed_m_s: float | None = field(default=None, metadata=_SPEED)
    climb_speed_m_s: float | None = field(default=None, metadata=_SPEED)
    descent_speed_m_s: float | None = field(default=None, metadata=_SPEED)
    yaw_deg: float | None = field(default=None, metadata=_YAW)
    hold_s: float = field(default=0.0, metadata={"min": 0.0, "max": 86_400.0})


@dataclass(frozen=True)
class MissionPlan:
    """A home-relative path: take off, fly the waypoints in order, optionally land."""

    takeoff: Takeoff
    waypoints: tuple[Waypoint, ...] = ()
    land: bool = True
    land_speed_m_s: float | None = field(default=None, metadata=_SPEED)
    description: str = ""


def _nan_if_none(value: float | None) -> float:
    return math.nan if value is None else float(value)


def _change_speed(speed_type: int, speed_m_s: float) -> dict:
    # MAV_CMD_DO_CHANGE_SPEED: param1 speed type, param2 m/s, param3 -1 = throttle unchanged.
    return dict(frame=mavlink.MAV_FRAME_MISSION, command=mavlink.MAV_CMD_DO_CHANGE_SPEED,
                param1=float(speed_type), param2=float(speed_m_s), param3=-1.0, param4=0.0,
                x=0, y=0, z=0.0)


def items_from_plan(plan: MissionPlan) -> tuple[MissionItem, ...]:
    """The MISSION_ITEM_INT list for ``plan``.

    Waypoints are MAV_FRAME_LOCAL_NED (exact to 0.1 mm, no home needed). NAV_TAKEOFF
    is MAV_FRAME_GLOBAL_RELATIVE_ALT_INT with x = y = 0 ("climb where you stand",
    the navigator climbs vertically) so that z is unambiguously metres above home.
    A DO_CHANGE_SPEED precedes a leg for each of its speeds (ground, then climb, then
    descent) that differs from the one in force. The navigator times a 3-D leg as
    max(length / ground speed, climb / climb speed, descent / descent speed).
    """
    raw: list[dict] = []
    t = plan.takeoff
    if t.climb_speed_m_s is not None:
        raw.append(_change_speed(mavlink.SPEED_TYPE_CLIMB_SPEED, t.climb_speed_m_s))
    raw.append(dict(frame=mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, command=mavlink.MAV_CMD_NAV_TAKEOFF,
                    param1=0.0, param2=0.0, param3=0.0, param4=_nan_if_none(t.yaw_deg),
                    x=0, y=0, z=float(t.alt_m)))
    in_force = {mavlink.SPEED_TYPE_CLIMB_SPEED: t.climb_speed_m_s}
    north, east = 0.0, 0.0
    for wp in plan.waypoints:
        for kind, value in ((mavlink.SPEED_TYPE_GROUNDSPEED, wp.speed_m_s),
                            (mavlink.SPEED_TYPE_CLIMB_SPEED, wp.climb_speed_m_s),
                            (mavlink.SPEED_TYPE_DESCENT_SPEED, wp.descent_speed_m_s)):
            if value is not None and value != in_force.get(kind):
                in_force[kind] = value
                raw.append(_change_speed(kind, value))
        north, east = wp.north_m, wp.east_m
        raw.append(dict(frame=mavlink.MAV_FRAME_LOCAL_NED, command=mavlink.MAV_CMD_NAV_WAYPOINT,
                        param1=float(wp.hold_s), param2=0.0, param3=0.0, param4=_nan_if_none(wp.yaw_deg),
                        x=round(north * _LOCAL_SCALE), y=round(east * _LOCAL_SCALE), z=-float(wp.alt_m)))
    if plan.land:
        if plan.land_speed_m_s is not None:
            raw.append(_change_speed(mavlink.SPEED_TYPE_DESCENT_SPEED, plan.land_speed_m_s))
        raw.append(dict(frame=mavlink.MAV_FRAME_LOCAL_NED, command=mavlink.MAV_CMD_NAV_LAND,
                        param1=0.0, param2=0.0, param3=0.0, param4=math.nan,
                        x=round(north * _LOCAL_SCALE), y=round(east * _LOCAL_SCALE), z=0.0))
    return tuple(MissionItem(seq=i, current=0, autocontinue=1, **r) for i, r in enumerate(raw))


def load_plan_text(text: str, source: str) -> MissionPlan:
    return build(MissionPlan, parse_text(text, source), source=source)


# ---- QGC WPL 110 ----------------------------------------------------------------------

@dataclass(frozen=True)
class WplMission:
    items: tuple[MissionItem, ...]
    home: MissionItem | None = None      # the line-0 home marker, when present


def is_home_marker(item: MissionItem) -> bool:
    return (item.seq == 0 and item.command == mavlink.MAV_CMD_NAV_WAYPOINT
            and item.frame in (mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_FRAME_GLOBAL_INT))


_INT32 = 2 ** 31
_FLOAT32_MAX = 3.4028234663852886e38
# (name, largest value) of the whole-number fields, in file order (MISSION_ITEM_INT widths)
_WHOLE_FIELDS = (("seq", 2 ** 16 - 1), ("current", 1), ("frame", 2 ** 8 - 1), ("command", 2 ** 16 - 1))


class _BadField(ValueError):
    """One WPL field out of range; the message names it."""


def _whole(text: str, name: str, top: int) -> int:
    value = int(text)
    if not 0 <= value <= top:
        raise _BadField(f"{name} {value} outside 0..{top}")
    return value


def _number(text: str, name: str, nan_ok: bool) -> float:
    value = float(text)
    if math.isnan(value) and nan_ok:
        return value
    if not math.isfinite(value):
        raise _BadField(f"{name} {quote(text)} is not a finite number")
    if abs(value) > _FLOAT32_MAX:
        raise _BadField(f"{name} {quote(text)} is too large for MISSION_ITEM_INT (float32)")
    return value


def _wire_int(value: float, scale: float, name: str, limit: float) -> int:
    if abs(value) > limit:
        raise _BadField(f"{name} {value:g} outside -{limit:g}..{limit:g}")
    scaled = round(value * scale)
    if not -_INT32 <= scaled < _INT32:
        raise _BadField(f"{name} {value:g} does not fit MISSION_ITEM_INT")
    return scaled


def _item_from_wpl_fields(f: list[str]) -> MissionItem:
    seq, current, frame, command = (_whole(v, name, top) for v, (name, top) in zip(f[:4], _WHOLE_FIELDS))
    p1, p2, p3, p4 = (_number(v, f"param{i}", nan_ok=True) for i, v in enumerate(f[4:8], start=1))
    x, y, z = (_number(v, name, nan_ok=False) for v, name in zip(f[8:11], ("x", "y", "z")))
    autocontinue = _whole(f[11], "autocontinue", 1)
    if frame in _GLOBAL_TO_INT or frame in _GLOBAL_INT_FRAMES:
        ix, iy = _wire_int(x, _DEG_SCALE, "latitude", 90.0), _wire_int(y, _DEG_SCALE, "longitude", 180.0)
        frame = _GLOBAL_TO_INT.get(frame, frame)
    elif frame in _LOCAL_FRAMES:
        limit = _INT32 / _LOCAL_SCALE
        ix, iy = _wire_int(x, _LOCAL_SCALE, "x", limit), _wire_int(y, _LOCAL_SCALE, "y", limit)
    else:
        ix, iy = _wire_int(x, 1.0, "x", _INT32), _wire_int(y, 1.0, "y", _INT32)
    return MissionItem(seq, frame, command, current, autocontinue, p1, p2, p3, p4, ix, iy, z)


def parse_wpl(text: str, source: str) -> WplMission:
    """Parse QGC WPL 110 text; ConfigError names the file and line on any problem."""
    lines = text.splitlines()
    header = lines[0].strip() if lines else ""
    if header != WPL_HEADER:
        raise ConfigError(f"{source}: line 1: not a {WPL_HEADER} file (header {quote(header)})")
    items: list[MissionItem] = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = line.split()
        if len(fields) != 12:
            raise ConfigError(f"{source}: line {number}: expected 12 fields, got {len(fields)}")
        try:
            items.append(_item_from_wpl_fields(fields))
        except _BadField as exc:
            raise ConfigError(f"{source}: line {number}: {exc}") from None
        except ValueError:
            raise ConfigError(f"{source}: line {number}: not a number in {quote(line.strip())}") from None
    home = None
    if items and is_home_marker(items[0]):
        home, items = items[0], items[1:]
    return WplMission(tuple(replace(it, seq=i) for i, it in enumerate(items)), home)


def _wpl_line(item: MissionItem, seq: int) -> str:
    frame = _INT_TO_GLOBAL.get(item.frame, item.frame)
    if item.frame in _GLOBAL_INT_FRAMES or item.frame in _GLOBAL_TO_INT:
        x, y = f"{item.x / _DEG_SCALE:.7f}", f"{item.y / _DEG_SCALE:.7f}"
    elif item.frame in _LOCAL_FRAMES:
        x, y = f"{item.x / _LOCAL_SCALE:.4f}", f"{item.y / _LOCAL_SCALE:.4f}"
    else:
        x, y = str(item.x), str(item.y)
    numbers = [repr(float(v)) for v in (item.param1, item.param2, item.param3, item.param4)]
    return "\t".join([str(seq), str(item.current), str(frame), str(item.command), *numbers,
                      x, y, repr(float(item.z)), str(item.autocontinue)])


def format_wpl(items: tuple[MissionItem, ...] | list[MissionItem],
               home: tuple[float, float, float] | None = None) -> str:
    """WPL 110 text; ``home`` (lat_deg, lon_deg, alt_msl_m) becomes the line-0 marker."""
    lines = [WPL_HEADER]
    offset = 0
    if home is not None:
        marker = MissionItem(0, mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_CMD_NAV_WAYPOINT, 1, 1,
                             0.0, 0.0, 0.0, 0.0, round(home[0] * _DEG_SCALE),
                             round(home[1] * _DEG_SCALE), float(home[2]))
        lines.append(_wpl_line(marker, 0))
        offset = 1
    lines += [_wpl_line(it, i + offset) for i, it in enumerate(items)]
    return "\n".join(lines) + "\n"


def localize_to_global(items, home: GeoOrigin) -> tuple[MissionItem, ...]:
    """LOCAL_NED items -> GLOBAL_RELATIVE_ALT_INT around ``home`` (for map-based tools).

    A "climb where you stand" NAV_TAKEOFF (x = y = 0) is placed at home, so that
    QGroundControl and MAVProxy do not draw it at latitude 0, longitude 0.
    Positions round to 1e-7 deg (about 1 cm): the global form is not exact.
    """
    out = []
    home_x, home_y = round(home.lat_deg * _DEG_SCALE), round(home.lon_deg * _DEG_SCALE)
    for it in items:
        if it.frame == mavlink.MAV_FRAME_LOCAL_NED:
            lat, lon, _ = home.to_geodetic(it.x / _LOCAL_SCALE, it.y / _LOCAL_SCALE, 0.0)
            it = replace(it, frame=mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                         x=round(lat * _DEG_SCALE), y=round(lon * _DEG_SCALE), z=0.0 - it.z)
        elif it.command == mavlink.MAV_CMD_NAV_TAKEOFF and it.x == 0 and it.y == 0:
            it = replace(it, x=home_x, y=home_y)
        out.append(it)
    return tuple(out)


# ---- files ----------------------------------------------------------------------------

def load_mission(path: str | Path) -> tuple[MissionItem, ...]:
    """Items from a WPL 110 file (recognised by its header) or a YAML path file."""
    path = Path(path)
    text = read_text(path)
    if text.lstrip().startswith("QGC WPL"):
        return parse_wpl(text, str(path)).items
    if path.suffix.lower() in (".yaml", ".yml"):
        return items_from_plan(load_plan_text(text, str(path)))
    raise ConfigError(f"{path}: unknown mission format (expected a .yaml path file or {WPL_HEADER} text)")


def save_wpl(path: str | Path, items, home: tuple[float, float, float] | None = None) -> None:
    Path(path).write_text(format_wpl(items, home))
