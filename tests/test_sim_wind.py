"""Wind: steady wind + Dryden turbulence (sim/physics/wind.py), drag on the air-relative velocity,
the sim parameters and flags, and the scenario key."""
import math
from pathlib import Path

import numpy as np
import pytest

from ground.scenario import load_scenario, sim_wind_args
from mqshared.airframe import load_airframe
from mqshared.strict_yaml import ConfigError
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import load_sim_config
from sim.physics import hover_speeds, make_plant
from sim.physics.wind import L_HORIZONTAL_M, Wind, steady_wind_W

ROOT = Path(__file__).resolve().parents[1]


def test_steady_wind_blows_from_its_direction():
    n, e, d = steady_wind_W(3.0, 0.0)          # from the north: the air moves south
    assert (n, e, d) == pytest.approx((-3.0, 0.0, 0.0))
    n, e, _ = steady_wind_W(2.0, 270.0)        # from the west: the air moves east
    assert (n, e) == pytest.approx((0.0, 2.0), abs=1e-12)


def test_turbulence_has_its_sigma_and_correlation_and_is_seeded():
    def series(seed):
        w = Wind(np.random.default_rng(seed), 0.004)
        w.set(3.0, 0.0, 1.0)
        return np.array([w.step() for _ in range(200_000)])
    a, b = series(5), series(5)
    assert np.array_equal(a, b)                 # same seed, same gusts
    gust_n = a[:, 0] + 3.0
    assert np.std(gust_n) == pytest.approx(1.0, rel=0.1)
    assert np.std(a[:, 2]) == pytest.approx(1.0 / 1.96, rel=0.1)
    lag = int(round(L_HORIZONTAL_M / 3.0 / 0.004))      # one correlation time: r = 1/e
    r = np.corrcoef(gust_n[:-lag], gust_n[lag:])[0, 1]
    assert r == pytest.approx(math.exp(-1.0), abs=0.08)


def test_no_turbulence_draws_nothing():
    rng = np.random.default_rng(1)
    w = Wind(rng, 0.004)
    w.set(3.0, 90.0, 0.0)
    assert w.step() == pytest.approx((0.0, -3.0, 0.0), abs=1e-12)
    assert rng.standard_normal() == np.random.default_rng(1).standard_normal()


def _hover(plant_kw=None, air=None, quad=None, seconds=2.0):
    af = load_airframe(DEFAULT_AIRFRAME)
    plant = make_plant("rigid", af)
    w = hover_speeds(af)
    plant.reset(p_W_m=(0.0, 0.0, -3.0), rotor_speed_rad_s=w)
    if air is not None:
        plant.set_air(air, quad)
    for _ in range(int(seconds / plant.dt_s)):
        plant.step(w)
    return plant.truth()


def test_drag_acts_on_the_air_relative_velocity():
    still = _hover()
    assert still.v_W_m_s[0] == pytest.approx(0.0, abs=1e-9)
    breeze = _hover(air=(3.0, 0.0, 0.0), quad=0.5 * 1.225 * 0.05)
    vx = breeze.v_W_m_s[0]
    # the drag pushes downwind: starting at rest, F = c 9 + k 3 = 0.28 N, a = 0.11 m/s^2 -> ~0.2 m/s in 2 s
    assert 0.15 < vx < 0.25
    assert breeze.a_W_m_s2[0] > 0.0
    linear_only = _hover(air=(3.0, 0.0, 0.0), quad=0.0)
    assert linear_only.v_W_m_s[0] == pytest.approx(2.0 * 1e-3 * 3.0 / 2.45, rel=0.02)


def test_zero_wind_is_the_same_flight_bit_for_bit():
    assert _hover() == _hover(air=(0.0, 0.0, 0.0), quad=0.0)


def test_wind_is_refused_on_the_paper_model():
    plant = make_plant("paper", load_airframe(DEFAULT_AIRFRAME))
    with pytest.raises(ValueError, match="rigid"):
        plant.set_air((1.0, 0.0, 0.0))
    config = load_sim_config(DEFAULT_CONFIG)
    with pytest.raises(ValueError, match="rigid"):
        build_simulation(config, load_airframe(DEFAULT_AIRFRAME), "paper", wind={"SIM_WIND_SPD": 2.0})


def test_sim_params_set_the_wind_and_its_turbulence_does_not_change_the_sensor_noise():
    config = load_sim_config(DEFAULT_CONFIG)
    af = load_airframe(DEFAULT_AIRFRAME)

    def run(wind):
        sim = build_simulation(config, af, "rigid", seed=3, init_pos_ned_m=(0.0, 0.0, -3.0), wind=wind)
        w = hover_speeds(af)
        for _ in range(250):
            sim.advance(w)
        return sim
    calm, windy = run(None), run({"SIM_WIND_SPD": 3.0, "SIM_WIND_DIR": 180.0, "SIM_WIND_TURB": 1.0,
                                  "SIM_DRAG_CDA": 0.05})
    assert windy.params.get("SIM_WIND_SPD") == 3.0
    assert windy.plant.truth().v_W_m_s[0] > 0.05 > abs(calm.plant.truth().v_W_m_s[0])   # from the south
    assert windy.sensors._gauss(5) == calm.sensors._gauss(5)


def test_scenario_wind_key_becomes_sim_flags(tmp_path):
    scn, _ = load_scenario(ROOT / "configs" / "scenarios" / "task1_rigid_wind.yaml")
    args = sim_wind_args(scn)
    assert args[args.index("--wind-speed") + 1] == "3.0"
    assert args[args.index("--wind-dir") + 1] == "270.0"
    assert args[args.index("--wind-turb") + 1] == "1.0"
    src = (ROOT / "configs" / "scenarios" / "task1_rigid_wind.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(src.replace("model: rigid", "model: paper").replace("../missions", str(ROOT / "configs/missions")))
    with pytest.raises(ConfigError, match="wind"):
        load_scenario(bad)
    typo = tmp_path / "typo.yaml"
    typo.write_text(src.replace("turbulence:", "turbulance:").replace("../missions", str(ROOT / "configs/missions")))
    with pytest.raises(ConfigError, match="turbulance"):
        load_scenario(typo)
