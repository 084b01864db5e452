"""The flight-logic parameters of the commander and the navigator.

Owns: FlightParams, one frozen dataclass whose fields carry MAVLink parameter
metadata ({"param", "min", "max", "unit", "doc"}), so that
``mqshared.params.specs_from_dataclass(FlightParams)`` publishes them, and
``load_flight_params`` for the defaults in configs/autopilot/flight.yaml.
Names follow PX4 where PX4 has the same quantity (MIS_TAKEOFF_ALT is what MAVSDK
reads for takeoff). Altitudes are metres above home, speeds m/s, times s: sim
time, except COM_DL_LOSS_T, which is wall time (a person is on the other side).

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path

from mqshared.strict_yaml import ConfigError, load_file, parse_text, read_text

DEFAULT_PATH = Path("configs/autopilot/flight.yaml")


def _p(param: str, lo: float, hi: float, unit: str, doc: str) -> dict:
    return {"param": param, "min": lo, "max": hi, "unit": unit, "doc": doc}


@dataclass(frozen=True)
class FlightParams:
    takeoff_alt_m: float = field(default=2.5, metadata=_p(
        "MIS_TAKEOFF_ALT", 0.5, 100.0, "m", "Takeoff altitude above home when none is commanded"))
    cruise_speed_m_s: float = field(default=1.0, metadata=_p(
        "MPC_XY_CRUISE", 0.1, 10.0, "m/s", "Default speed along mission legs and RTL"))
    climb_speed_m_s: float = field(default=1.0, metadata=_p(
        "MPC_Z_VEL_MAX_UP", 0.1, 5.0, "m/s", "Default and maximum climb rate of a leg"))
    descent_speed_m_s: float = field(default=0.7, metadata=_p(
        "MPC_Z_VEL_MAX_DN", 0.1, 5.0, "m/s", "Default and maximum descent rate of a leg"))
    land_speed_m_s: float = field(default=0.4, metadata=_p(
        "MPC_LAND_SPEED", 0.05, 2.0, "m/s", "Descent rate of the final descent of LAND and RTL"))
    rtl_return_alt_m: float = field(default=5.0, metadata=_p(
        "RTL_RETURN_ALT", 1.0, 100.0, "m", "RTL climbs to this altitude above home if below it"))
    acceptance_radius_m: float = field(default=1.0, metadata=_p(
        "NAV_ACC_RAD", 0.05, 10.0, "m", "Distance within which a mission item counts as reached"))
    land_sink_m: float = field(default=0.5, metadata=_p(
        "NAV_LND_SINK", 0.0, 2.0, "m",
        "The land reference ends this far below home so thrust falls at touchdown"))
    gcs_loss_timeout_s: float = field(default=10.0, metadata=_p(
        "COM_DL_LOSS_T", 1.0, 300.0, "s", "Wall time without a GCS message before the GCS-loss failsafe"))
    gcs_loss_action: int = field(default=2, metadata=_p(
        "NAV_DLL_ACT", 0, 3, "", "GCS-loss action: 0 none, 1 hold, 2 RTL, 3 land"))
    disarm_after_land_s: float = field(default=2.0, metadata=_p(
        "COM_DISARM_LAND", 0.0, 20.0, "s", "Delay from touchdown to auto-disarm in LAND/RTL"))
    land_trigger_time_s: float = field(default=1.0, metadata=_p(
        "LNDMC_TRIG_TIME", 0.1, 10.0, "s", "Landed conditions must hold this long to detect touchdown"))
    land_max_vz_m_s: float = field(default=0.25, metadata=_p(
        "LNDMC_Z_VEL_MAX", 0.01, 2.0, "m/s", "Landed only while the vertical speed is below this"))
    land_max_vxy_m_s: float = field(default=0.5, metadata=_p(
        "LNDMC_XY_VEL_MAX", 0.01, 5.0, "m/s", "Landed only while the horizontal speed is below this"))
    land_max_thrust_frac: float = field(default=0.8, metadata=_p(
        "LNDMC_THR_FRAC", 0.05, 1.0, "", "Landed only while thrust is below this fraction of hover"))
    takeoff_clear_alt_m: float = field(default=0.3, metadata=_p(
        "LNDMC_TKO_ALT", 0.05, 5.0, "m", "Climb above the takeoff point that ends the takeoff state"))


def load_flight_params(path: str | Path = DEFAULT_PATH) -> FlightParams:
    """FlightParams from a YAML file whose keys are the field names.

    Strict: unknown keys, wrong types, out-of-range values AND missing keys are
    ConfigErrors naming the file and key (the field defaults exist only so tests
    can build variants; the file must say every value).
    """
    params = load_file(path, FlightParams)
    data = parse_text(read_text(path), str(path)) or {}      # a mapping: load_file checked it
    for f in fields(FlightParams):
        if f.name not in data:
            raise ConfigError(f"{path}: {f.name}: missing key")
    return params
