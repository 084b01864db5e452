"""configs/autopilot/estimator.yaml, its EKF_* parameters, and the estimator factory."""
import dataclasses

import pytest

from autopilot.estimation import DEFAULT_ESTIMATOR, ESTIMATORS, EstimatorConfig, make_estimator
from autopilot.settings import load_estimator_config
from mqshared.params import ParamStore, apply_to_dataclass, specs_from_dataclass
from mqshared.strict_yaml import ConfigError

PATH = "configs/autopilot/estimator.yaml"


def test_the_repository_file_loads_and_makes_valid_parameters():
    cfg = load_estimator_config(PATH)
    specs = specs_from_dataclass(EstimatorConfig, cfg)          # checks ids and ranges
    names = [s.name for s in specs]
    assert len(names) == len(set(names)) and all(n.startswith("EKF_") for n in names)
    assert {"EKF_ATT_KP_TILT", "EKF_GPS_P_H", "EKF_BARO_NOISE", "EKF_MAG_DECL"} <= set(names)
    assert next(s for s in specs if s.name == "EKF_GATE_RESET").is_int


def test_a_parameter_write_reaches_the_running_estimator():
    cfg = load_estimator_config(PATH)
    store = ParamStore(specs_from_dataclass(EstimatorConfig, cfg))
    est, base = make_estimator("complementary", cfg), make_estimator("ekf", cfg)
    for e in (est, base):
        store.on_change(lambda name, value, e=e: e.configure(apply_to_dataclass(e.config, store)))
    assert store.set("EKF_ATT_KP_YAW", 1.5) is None
    assert est.attitude.kp_yaw == 1.5 and est.config.att_kp_yaw == 1.5
    assert store.set("EKF_ATT_KP_YAW", 50.0) is not None and est.attitude.kp_yaw == 1.5
    assert store.set("EKF_GATE", 4.0) is None and base.config.innov_gate_sigma == 4.0


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.update(typo_key=1.0), "typo_key: unknown key"),
    (lambda d: d.pop("baro_sigma_m"), "baro_sigma_m: missing key"),
    (lambda d: d.update(att_kp_tilt=-1.0), "att_kp_tilt: -1.0 is below the minimum"),
])
def test_mistakes_name_the_file_and_key(tmp_path, edit, message):
    data = {f.name: getattr(load_estimator_config(PATH), f.name)
            for f in dataclasses.fields(EstimatorConfig)}
    edit(data)
    bad = tmp_path / "estimator.yaml"
    bad.write_text("".join(f"{k}: {v}\n" for k, v in data.items()))
    with pytest.raises(ConfigError) as err:
        load_estimator_config(bad)
    assert str(bad) in str(err.value) and message in str(err.value)


def test_factory_names():
    cfg = load_estimator_config(PATH)
    assert ESTIMATORS == ("ekf", "complementary", "truth") and DEFAULT_ESTIMATOR == "ekf"
    assert [make_estimator(n, cfg).name for n in ESTIMATORS] == list(ESTIMATORS)
    with pytest.raises(ValueError, match="unknown estimator 'kalman'"):
        make_estimator("kalman", cfg)
