"""Flight parameters: the YAML defaults load strictly and become valid MAVLink parameters."""
from pathlib import Path

import pytest

from autopilot.navigation import FlightParams
from autopilot.settings import load_flight_params
from mqshared.params import ParamStore, apply_to_dataclass, specs_from_dataclass
from mqshared.strict_yaml import ConfigError


def test_yaml_defaults_equal_the_dataclass_defaults():
    assert load_flight_params() == FlightParams()


def test_every_field_is_a_parameter_with_a_px4_like_name():
    specs = {s.name: s for s in specs_from_dataclass(FlightParams, load_flight_params())}
    assert len(specs) == len(FlightParams.__dataclass_fields__)
    for name in ("MIS_TAKEOFF_ALT", "MPC_XY_CRUISE", "MPC_Z_VEL_MAX_UP", "MPC_Z_VEL_MAX_DN",
                 "MPC_LAND_SPEED", "RTL_RETURN_ALT", "NAV_ACC_RAD", "COM_DL_LOSS_T", "NAV_DLL_ACT"):
        assert name in specs and specs[name].unit is not None and specs[name].description
    assert specs["NAV_DLL_ACT"].is_int and (specs["NAV_DLL_ACT"].min, specs["NAV_DLL_ACT"].max) == (0, 3)
    assert specs["NAV_ACC_RAD"].default == 1.0 and specs["NAV_DLL_ACT"].default == 2


def test_param_writes_flow_back_into_the_dataclass():
    store = ParamStore(specs_from_dataclass(FlightParams))
    assert store.set("MPC_XY_CRUISE", 0.8) is None
    assert store.set("NAV_DLL_ACT", 5) is not None            # out of range: refused
    params = apply_to_dataclass(FlightParams(), store)
    assert params.cruise_speed_m_s == 0.8 and params.gcs_loss_action == 2


FULL = Path("configs/autopilot/flight.yaml").read_text()


@pytest.mark.parametrize("edit,needle", [
    (lambda t: t + "warp_m_s: 3\n", "warp_m_s: unknown key"),
    (lambda t: t.replace("gcs_loss_action: 2", "gcs_loss_action: 7"), "gcs_loss_action: 7 is above the maximum"),
    (lambda t: t.replace("land_speed_m_s: 0.4", "land_speed_m_s: .nan"), "land_speed_m_s: nan is not a finite"),
    (lambda t: t.replace("land_sink_m: 0.5", ""), "land_sink_m: missing key"),
])
def test_bad_files_name_file_and_key(tmp_path, edit, needle):
    path = tmp_path / "flight.yaml"
    path.write_text(edit(FULL))
    with pytest.raises(ConfigError) as err:
        load_flight_params(path)
    assert str(path) in str(err.value) and needle in str(err.value)
