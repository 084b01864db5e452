"""Strict config loading: unknown, missing, mistyped and out-of-range keys name file and key."""
from dataclasses import dataclass, field

import pytest

from mqshared.airframe import load_airframe
from mqshared.strict_yaml import ConfigError, load_file

AIRFRAME = "configs/airframes/modified_quadrotor.yaml"


@dataclass(frozen=True)
class Inner:
    gain: float = field(metadata={"min": 0.0, "max": 10.0})


@dataclass(frozen=True)
class Outer:
    name: str
    values: tuple[float, ...]
    inner: Inner
    flag: bool = False


def write(tmp_path, text):
    p = tmp_path / "c.yaml"
    p.write_text(text)
    return p


def test_paper_airframe_loads_with_paper_values():
    a = load_airframe(AIRFRAME)
    assert a.mass_kg == 2.45 and a.arm_length_m == 0.25
    assert a.inertia_kg_m2 == (0.038, 0.033, 0.079)
    assert a.rotors.thrust_coeff_n_s2 == (7e-7,) * 4 + (8e-6,) * 2
    assert a.rotors.drag_torque_coeff_n_m_s2 == (1e-8,) * 4 + (4e-7,) * 2
    assert a.rotor_inertia_kg_m2 == 5e-4


def test_good_file_and_exponent_floats(tmp_path):
    p = write(tmp_path, "name: a\nvalues: [1e-3, 2]\ninner: {gain: 1e0}\n")
    cfg = load_file(p, Outer)
    assert cfg.values == (0.001, 2.0) and cfg.inner.gain == 1.0 and cfg.flag is False


@pytest.mark.parametrize("text, needle", [
    ("name: a\nvalues: []\ninner: {gain: 1}\nextra: 3\n", "extra: unknown key"),
    ("name: a\nvalues: []\n", "inner: missing key"),
    ("name: a\nvalues: []\ninner: {gain: 1, typo: 2}\n", "inner.typo: unknown key"),
    ("name: a\nvalues: [x]\ninner: {gain: 1}\n", "values[0]: expected a number"),
    ("name: a\nvalues: []\ninner: {gain: 11}\n", "inner.gain: 11.0 is above the maximum 10.0"),
    ("name: a\nvalues: []\ninner: {gain: .nan}\n", "inner.gain: nan is not a finite number"),
    ("name: a\nvalues: []\ninner: {gain: 1}\nflag: 1\n", "flag: expected true or false"),
    ("name: [a\n", "not valid YAML at line"),
])
def test_errors_name_file_and_key(tmp_path, text, needle):
    p = write(tmp_path, text)
    with pytest.raises(ConfigError) as err:
        load_file(p, Outer)
    msg = str(err.value)
    assert msg.startswith(str(p)) and needle in msg and "\n" not in msg


def test_missing_file():
    with pytest.raises(ConfigError, match="file not found"):
        load_file("no/such.yaml", Outer)


@pytest.mark.parametrize("text, needle", [
    ("name: a\nname: b\nvalues: []\ninner: {gain: 1}\n", "c.yaml: not valid YAML at line 2: duplicate key 'name'"),
    ("name: &n a\nvalues: []\ninner: {gain: 1}\n", "line 1: anchors and aliases (&name, *name) are not allowed"),
    ("name: a\nvalues: " + "[" * 40 + "]" * 40 + "\ninner: {gain: 1}\n", "line 2: nested deeper than 32 levels"),
    ("name: a\nvalues: []\ninner: {gain: " + "9" * 400 + "}\n", "inner.gain: " + "9" * 37 + "... "
                                                                 "is too large for a number"),
    ("name: " + "x" * 10_000 + "\nvalues: []\ninner: {gain: 1}\nflag: " + "y" * 10_000 + "\n",
     "flag: expected true or false, got 'yyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyy..."),
])
def test_hostile_yaml_is_refused_in_a_short_line(tmp_path, text, needle):
    with pytest.raises(ConfigError) as err:
        load_file(write(tmp_path, text), Outer)
    assert needle in str(err.value) and len(str(err.value)) < len(str(tmp_path)) + 120


def test_a_utf8_bom_is_read_as_text(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_bytes("\ufeffname: a\nvalues: [1]\ninner: {gain: 2}\n".encode())
    assert load_file(p, Outer).inner.gain == 2.0
