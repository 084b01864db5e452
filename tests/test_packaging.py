"""What a wheel ships: every package of the tree, and every bundled data file under configs/.

The install itself (a wheel in a fresh venv, run from another directory) is a CI step:
.ci/wheel-check.
"""
import fnmatch
import tomllib
from pathlib import Path

import pytest

from mqshared.resources import bundled_scenarios, config_dir, config_path, scenario_path

ROOT = Path(__file__).resolve().parents[1]
SETUPTOOLS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def _data_dirs(folder: Path, package: str) -> set[str]:
    return {f"{package}.{d.name}" for d in folder.iterdir() if d.is_dir() and d.name != "__pycache__"}


def test_the_explicit_package_list_is_the_tree():
    """Code packages (an __init__.py) and the data folders setuptools must be told about."""
    found = {str(p.parent.relative_to(ROOT)).replace("/", ".")
             for top in ("autopilot", "sim", "ground", "mqshared", "mqharness") for p in (ROOT / top).rglob("__init__.py")}
    found |= {"mq_configs"} | _data_dirs(ROOT / "configs", "mq_configs") | {"ground.view.static"}
    assert set(SETUPTOOLS["packages"]) == found


def test_every_file_under_configs_is_package_data():
    globs = SETUPTOOLS["package-data"]["mq_configs"]
    assert SETUPTOOLS["package-dir"]["mq_configs"] == "configs"
    files = [str(p.relative_to(ROOT / "configs")) for p in (ROOT / "configs").rglob("*")
             if p.is_file() and "__pycache__" not in p.parts and p.name != "__init__.py"]
    missed = [f for f in files if not any(fnmatch.fnmatch(f, g) and f.count("/") == g.count("/") for g in globs)]
    assert files and not missed, missed


def test_resources_point_at_the_bundled_files():
    assert config_dir().samefile(ROOT / "configs")
    assert config_path("controllers", "at2fbc.yaml").is_file()
    assert "task1_rigid_ekf" in bundled_scenarios()


def test_a_scenario_argument_is_a_path_first_then_a_bundled_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert scenario_path("task1_rigid_ekf") == config_path("scenarios", "task1_rigid_ekf.yaml")
    (tmp_path / "task1_rigid_ekf").write_text("")           # a file of that name in the cwd wins
    assert scenario_path("task1_rigid_ekf") == Path("task1_rigid_ekf")
    with pytest.raises(ValueError, match="no bundled scenario"):
        scenario_path("no_such_scenario")
    assert scenario_path("my/own.yaml") == Path("my/own.yaml")


def test_mq_scenario_lists_the_bundled_scenarios(capsys):
    from ground.scenario_cli import main
    assert main(["list"]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert names == list(bundled_scenarios())


def test_an_unknown_scenario_name_is_one_line_and_exit_2(capsys, tmp_path, monkeypatch):
    from ground.scenario_cli import main
    monkeypatch.chdir(tmp_path)
    assert main(["run", "no_such_scenario"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("mq-scenario: ") and "no_such_scenario" in err and "\n" not in err
