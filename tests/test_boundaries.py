"""The three programs talk MAVLink only, and the pure layers stay pure (ast check)."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROGRAMS = ("sim", "autopilot", "ground")
PURE = (
    "sim/physics", "sim/sensors.py", "sim/faults.py", "sim/feasibility.py",
    "autopilot/control", "autopilot/allocation", "autopilot/estimation",
    "autopilot/navigation", "autopilot/mission", "autopilot/topics.py", "autopilot/commander.py",
    "autopilot/commander_types.py", "autopilot/commander_arming.py", "autopilot/commander_failsafe.py",
    "autopilot/commander_landing.py", "autopilot/pipeline.py", "autopilot/tuning.py", "mqshared/px4_modes.py", "mqshared/flight_modes.py",
    "mqshared/strict_yaml.py", "mqshared/params.py", "mqshared/airframe.py", "mqshared/mission_item.py",
    "mqshared/rotations.py", "mqshared/geo.py", "mqshared/names.py", "mqshared/metrics.py", "sim/simulation.py",
    "sim/config.py", "autopilot/fdi", "autopilot/fault_manager.py", "sim/physics/wind.py",
)
IMPURE_MODULES = {"pymavlink", "socket", "time", "threading", "asyncio", "select", "subprocess"}
# The layers that compute a flight read no files either: each program's settings/wiring module loads
# their data (autopilot/settings.py, sim/app.py) and hands them frozen dataclasses.
NO_FILES = ("autopilot/control", "autopilot/allocation", "autopilot/estimation", "autopilot/navigation",
            "autopilot/mission", "sim/physics", "autopilot/fdi", "autopilot/fault_manager.py")
FILE_MODULES = {"pathlib", "io", "os", "shutil", "glob", "importlib", "tempfile", "mqshared.resources"}
FILE_CALLS = {"open", "read_text", "read_bytes", "write_text", "write_bytes", "load_file", "load_airframe"}


def imported_roots(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    roots = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            roots.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            roots.add(node.module.split(".")[0])
    return roots


def py_files(rel: str) -> list[Path]:
    p = ROOT / rel
    if p.is_file():
        return [p]
    return sorted(p.rglob("*.py")) if p.is_dir() else []


@pytest.mark.parametrize("program", PROGRAMS)
def test_programs_do_not_import_each_other(program):
    others = set(PROGRAMS) - {program}
    bad = [f"{f.relative_to(ROOT)} imports {sorted(imported_roots(f) & others)}"
           for f in py_files(program) if imported_roots(f) & others]
    assert not bad, bad


def test_shared_package_imports_no_program():
    bad = [str(f.relative_to(ROOT)) for f in py_files("mqshared") if imported_roots(f) & set(PROGRAMS)]
    assert not bad, bad


HARNESS = "mqharness"       # the one package that may host the sim and the vehicle in one process


@pytest.mark.parametrize("package", PROGRAMS + ("mqshared",))
def test_only_the_harness_hosts_both_and_nothing_imports_it(package):
    """ground/ starts the harness as a program (python -m mqharness.run), never imports it."""
    bad = [str(f.relative_to(ROOT)) for f in py_files(package) if HARNESS in imported_roots(f)]
    assert not bad, bad


def test_the_harness_imports_no_ground():
    bad = [str(f.relative_to(ROOT)) for f in py_files(HARNESS) if "ground" in imported_roots(f)]
    assert py_files(HARNESS) and not bad, bad


@pytest.mark.parametrize("rel", PURE)
def test_pure_layers_do_no_io(rel):
    bad = []
    for f in py_files(rel):
        hits = imported_roots(f) & IMPURE_MODULES
        tree = ast.parse(f.read_text())
        prints = [n.lineno for n in ast.walk(tree)
                  if isinstance(n, ast.Call) and getattr(n.func, "id", None) == "print"]
        if hits or prints:
            bad.append(f"{f.relative_to(ROOT)}: imports {sorted(hits)} prints at {prints}")
    assert not bad, bad


def file_access(source: str) -> list[str]:
    """Imports of file-handling modules and calls that read or write files, by line."""
    bad = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            bad += [f"line {node.lineno}: import {a.name}" for a in node.names
                    if a.name in FILE_MODULES or a.name.split(".")[0] in FILE_MODULES]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = {a.name for a in node.names}
            if node.module in FILE_MODULES or node.module.split(".")[0] in FILE_MODULES or names & FILE_CALLS:
                bad.append(f"line {node.lineno}: from {node.module} import {', '.join(sorted(names))}")
        elif isinstance(node, ast.Call):
            name = getattr(node.func, "id", None) or getattr(node.func, "attr", None)
            if name in FILE_CALLS:
                bad.append(f"line {node.lineno}: {name}()")
    return bad


@pytest.mark.parametrize("rel", NO_FILES)
def test_pure_layers_read_no_files(rel):
    bad = [f"{f.relative_to(ROOT)} {v}" for f in py_files(rel) for v in file_access(f.read_text())]
    assert not bad, bad


@pytest.mark.parametrize("source", ["from pathlib import Path\n", "import os.path\n", "x = open('f')\n",
                                    "p.read_text()\n", "from mqshared.strict_yaml import load_file\n",
                                    "from mqshared.resources import config_path\n"])
def test_file_checker_sees_each_kind(source):
    assert file_access(source)


def test_checker_sees_a_violation(tmp_path):
    f = tmp_path / "x.py"
    f.write_text("import socket\nfrom autopilot.control import at2fbc\n")
    assert imported_roots(f) == {"socket", "autopilot"}


# The rotor-effectiveness estimator and the fault manager see only what the vehicle has (issue 10):
# the IMU, their own commands, the nominal airframe. Their imports are an allowlist, and no name
# or text of theirs refers to the plant's faults, the schedule or the sim's parameters.
FDI_FILES = ("autopilot/fdi", "autopilot/fault_manager.py")
FDI_IMPORTS = {"__future__", "math", "dataclasses", "enum", "itertools", "mqshared.airframe",
               "mqshared.relaxed_hover",         # the relaxed-hover physics of the nominal airframe (issue 11)
               "autopilot.commander_types", "autopilot.fdi", "autopilot.fdi.decision",
               "autopilot.fdi.effectiveness", "autopilot.fdi.feasibility"}
FDI_FORBIDDEN = ("SIM_", "set_loss", "losses", "schedule", "FaultEvent", "PlantChange", "truth",
                 "GroundTruth", "mass_scale", "inertia_scale", "on_truth")


def fdi_leaks(source: str) -> list[str]:
    bad = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            bad += [f"line {node.lineno}: import {a.name}" for a in node.names if a.name not in FDI_IMPORTS]
        elif isinstance(node, ast.ImportFrom) and (node.level or node.module not in FDI_IMPORTS):
            bad.append(f"line {node.lineno}: from {node.module}")
        names = []
        if isinstance(node, ast.Name):
            names.append(node.id)
        elif isinstance(node, ast.Attribute):
            names.append(node.attr)
        elif isinstance(node, ast.arg):
            names.append(node.arg)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and not isinstance(
                getattr(node, "parent", None), ast.Expr):
            names.append(node.value)
        bad += [f"line {node.lineno}: {n!r}" for n in names for word in FDI_FORBIDDEN if word in n]
    return bad


def _strip_docstrings(source: str) -> str:
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) and \
                isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str):
            body[0] = ast.Pass()
    return ast.unparse(tree)


@pytest.mark.parametrize("rel", FDI_FILES)
def test_fdi_never_sees_the_plants_faults(rel):
    files = py_files(rel)
    assert files
    bad = [f"{f.relative_to(ROOT)} {v}" for f in files for v in fdi_leaks(_strip_docstrings(f.read_text()))]
    assert not bad, bad


@pytest.mark.parametrize("source", ["import sim.physics\n", "from ground import report\n",
                                    "x = sim.params.get('SIM_MOT1_LOSS')\n", "def f(losses): pass\n",
                                    "k = plant.truth().omega_B_rad_s\n", "import numpy\n"])
def test_fdi_checker_sees_each_leak(source):
    assert fdi_leaks(source)
