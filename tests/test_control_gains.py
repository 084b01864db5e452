"""Controllers by name, strict gains files, gains as MAVLink parameters (autopilot/control)."""
import dataclasses
import math
import os
import subprocess
import sys

import pytest

from autopilot.control import CONTROLLERS, gains_class, make_controller
from autopilot.settings import load_gains
from conftest import ROOT as REPO_ROOT
from autopilot.topics import Reference, StateEstimate, Wrench
from mqshared.airframe import load_airframe
from mqshared.params import ParamStore, apply_to_dataclass, specs_from_dataclass
from mqshared.rotations import quat_from_euler
from mqshared.strict_yaml import ConfigError

NOMINAL = load_airframe(REPO_ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
PREFIX = {"at2fbc": "AT_", "bc": "BC_", "ibsmc": "IB_", "gfdtsmc": "GF_", "pid": "PID_"}


def hover(t_us=0, yaw=0.2):
    est = StateEstimate(t_us, (0.0, 0.0, -3.0), (0.0, 0.0, 0.0), quat_from_euler(0.0, 0.0, yaw),
                        (0.0, 0.0, yaw), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    ref = Reference(t_us, (0.0, 0.0, -3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), yaw)
    return est, ref


@pytest.mark.parametrize("name", CONTROLLERS)
def test_every_gain_is_a_documented_parameter(name):
    gains = load_gains(name)
    cls = gains_class(name)
    specs = specs_from_dataclass(cls, gains)
    fields = dataclasses.fields(cls)
    assert len(specs) == len(fields), "every gain must carry parameter metadata"
    ids = [s.name for s in specs]
    assert len(set(ids)) == len(ids)
    for spec, f in zip(specs, fields):
        assert spec.name.startswith(PREFIX[name]) and len(spec.name) <= 16
        assert spec.min < spec.max and spec.description, f.name
        assert "unit" in f.metadata
    store = ParamStore(specs)          # defaults inside their ranges, or this raises
    assert apply_to_dataclass(gains, store) == gains


@pytest.mark.parametrize("name", CONTROLLERS)
def test_hover_equilibrium_and_reset(name):
    ctl = make_controller(name, NOMINAL, load_gains(name))
    assert ctl.name == name
    est, ref = hover()
    u = None
    for k in range(50):
        u = ctl.update(k * 0.004, 0.004, est, ref)
    weight = NOMINAL.mass_kg * NOMINAL.gravity_m_s2
    assert isinstance(u, Wrench)
    assert u.thrust_n == pytest.approx(weight, rel=1e-6)
    assert max(abs(u.roll_nm), abs(u.pitch_nm), abs(u.yaw_nm)) < 1e-9
    assert all(math.isfinite(v) for v in ctl.diagnostics().values())
    ctl.reset()


def test_at2fbc_reset_clears_and_set_gains_keeps_adaptation():
    ctl = make_controller("at2fbc", NOMINAL, load_gains("at2fbc"))
    est, ref = hover()
    moved = dataclasses.replace(ref, p_W_m=(0.5, -0.3, -3.2), yaw_rad=0.3)
    for k in range(100):
        ctl.update(k * 0.004, 0.004, est, moved)
    before = ctl.diagnostics()
    assert before["theta_norm_phi"] > 0.0 and before["theta_norm_z"] > 0.0
    ctl.set_gains(dataclasses.replace(ctl.gains, k1_phi=30.0))
    after = ctl.diagnostics()
    for key in ("theta_norm_phi", "theta_norm_theta", "k2_psi"):
        assert after[key] == before[key]
    u_same = ctl.update(1.0, 0.004, est, moved)
    ctl.reset()
    assert ctl.diagnostics()["theta_norm_phi"] == 0.0
    assert ctl.diagnostics()["k2_z"] == ctl.gains.k2_init
    assert ctl.update(1.0, 0.004, est, moved) != u_same


def test_deterministic():
    a, b = (make_controller("at2fbc", NOMINAL, load_gains("at2fbc")) for _ in range(2))
    est, ref = hover()
    ref = dataclasses.replace(ref, p_W_m=(1.0, 0.0, -3.0))
    assert [a.update(k * 0.004, 0.004, est, ref) for k in range(30)] == \
        [b.update(k * 0.004, 0.004, est, ref) for k in range(30)]


def test_table1_file_is_the_paper(tmp_path):
    g = load_gains("at2fbc", REPO_ROOT / "configs" / "controllers" / "at2fbc_table1.yaml")
    assert (g.k1_z, g.k1_phi, g.k1_theta, g.k1_psi) == (2.0, 2.0, 2.0, 2.0)
    assert (g.k2_init, g.sigma_theta, g.gamma_theta, g.sigma_k, g.eps) == (1.0, 1e-2, 100.0, 0.1, 1e-3)


@pytest.mark.timeout(60)
def test_default_path_does_not_depend_on_cwd(tmp_path):
    code = "from autopilot.settings import load_gains; print(load_gains('pid').pos_p_xy)"
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(REPO_ROOT)}, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "0.95"


def test_strict_files_name_file_and_key(tmp_path):
    src = (REPO_ROOT / "configs" / "controllers" / "bc.yaml").read_text()
    bad = tmp_path / "bc.yaml"
    bad.write_text(src + "alpha7: 1.0\n")
    with pytest.raises(ConfigError, match=r"bc\.yaml: alpha7: unknown key"):
        load_gains("bc", bad)
    bad.write_text(src.replace("lambda6: 52.42\n", ""))
    with pytest.raises(ConfigError, match=r"bc\.yaml: lambda6: missing key"):
        load_gains("bc", bad)
    bad.write_text(src.replace("alpha1: 2.8", "alpha1: 500.0"))
    with pytest.raises(ConfigError, match="alpha1: 500.0 is above the maximum"):
        load_gains("bc", bad)


def test_at2fbc_refuses_non_hurwitz_surfaces():
    g = load_gains("at2fbc")
    with pytest.raises(ValueError, match="Hurwitz"):
        dataclasses.replace(g, c2_phi=10.0)          # c3 |c1| < |c2|
    with pytest.raises(ValueError, match="Hurwitz"):
        dataclasses.replace(g, c1_theta=0.0)


def test_names_and_gain_types_are_checked():
    with pytest.raises(ValueError, match="unknown controller"):
        make_controller("lqr", NOMINAL, load_gains("pid"))
    with pytest.raises(ValueError, match="gains must be"):
        make_controller("bc", NOMINAL, load_gains("pid"))
