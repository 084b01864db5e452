"""The plant's rotor set comes from the airframe's rotor table; the six-rotor unrolled wrench is the
fast path, checked here against the general sum over the table; and sim/physics imports in no cycle."""
import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from mqshared.airframe import ROTOR_XY_UNIT, SPIN_SIGN_EQ2, SPIN_SIGN_PHYSICAL, YAW_SIGN, load_airframe, rotor_table
from sim.physics.rotors import FAULT_MODELS, RotorModel, effectiveness_matrix

ROOT = Path(__file__).resolve().parents[1]
AF = load_airframe(ROOT / "configs" / "airframes" / "modified_quadrotor.yaml")


def test_the_table_is_the_layout_and_the_files_coefficients():
    table = rotor_table(AF)
    assert len(table) == 6
    for i, r in enumerate(table):
        assert r.position_B_m == (ROTOR_XY_UNIT[i][0] * AF.arm_length_m, ROTOR_XY_UNIT[i][1] * AF.arm_length_m, 0.0)
        assert (r.reaction_sign, r.spin_sign) == (YAW_SIGN[i], AF.rotors.spin_sign[i])
        assert r.thrust_coeff_n_s2 == AF.rotors.thrust_coeff_n_s2[i]
        assert r.drag_torque_coeff_n_m_s2 == AF.rotors.drag_torque_coeff_n_m_s2[i]
        assert r.speed_max_rad_s == AF.rotors.speed_max_rad_s[i]


def other_airframe():
    """Another airframe: longer arms, unequal rotors (the table follows the file)."""
    rotors = dataclasses.replace(AF.rotors, thrust_coeff_n_s2=(6e-7, 7e-7, 8e-7, 9e-7, 7e-6, 9e-6),
                                 drag_torque_coeff_n_m_s2=(1e-8, 2e-8, 3e-8, 4e-8, 3e-7, 5e-7))
    return dataclasses.replace(AF, arm_length_m=0.4, rotor_inertia_kg_m2=7e-4, rotors=rotors)


@pytest.mark.parametrize("airframe", [AF, other_airframe()], ids=["file", "other"])
@pytest.mark.parametrize("spin", [SPIN_SIGN_PHYSICAL, SPIN_SIGN_EQ2], ids=["physical", "eq2"])
@pytest.mark.parametrize("fault_model", FAULT_MODELS)
def test_the_unrolled_fast_path_is_the_general_sum_over_the_table(airframe, spin, fault_model):
    rotors = RotorModel(airframe, spin, fault_model)
    rng = np.random.default_rng(11)
    for _ in range(50):
        rotors.set_losses(tuple(rng.uniform(0.0, 1.0, 6)), tuple(rng.uniform(0.0, 1e6, 6)))
        w = tuple(rng.uniform(0.0, 2100.0, 6))
        w_sq = tuple(x * x for x in w)
        fast, general = rotors.wrench(w_sq, w), rotors.wrench_general(w_sq, w)
        scale = [max(abs(v), 1e-12) for v in general]
        assert all(abs(f - g) <= 1e-12 * s for f, g, s in zip(fast, general, scale)), (fast, general)


def test_the_effectiveness_matrix_moves_with_the_table():
    """Eq. (5) from the table: r x F and the reaction per rotor; arm length scales roll/pitch only."""
    b, b2 = np.array(effectiveness_matrix(AF)), np.array(effectiveness_matrix(other_airframe()))
    kt = np.array(other_airframe().rotors.thrust_coeff_n_s2)
    assert np.array_equal(b2[0], kt)
    assert np.array_equal(b2[1], [0.4 * kt[0], 0.0, -0.4 * kt[2], 0.0, 0.0, 0.0])
    assert np.array_equal(b2[2], [0.0, -0.4 * kt[1], 0.0, 0.4 * kt[3], 0.0, 0.0])
    assert np.array_equal(b[1][[0, 2]], [0.25 * 7e-7, -0.25 * 7e-7])


def _imports(path: Path) -> list[tuple[str, bool]]:
    """(module, inside a function) for every absolute import of ``path``."""
    tree, found = ast.parse(path.read_text()), []
    nested = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
              for n in ast.walk(f) if n is not f}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.module, id(node) in nested))
        elif isinstance(node, ast.Import):
            found += [(a.name, id(node) in nested) for a in node.names]
    return found


def test_sim_physics_imports_in_no_cycle_and_never_inside_a_function():
    pkg = ROOT / "sim" / "physics"
    graph = {}
    for f in sorted(pkg.glob("*.py")):
        name = "sim.physics" if f.stem == "__init__" else f"sim.physics.{f.stem}"
        found = _imports(f)
        assert not [m for m, inside in found if inside], f"{f.name} imports inside a function"
        graph[name] = {m for m, _ in found if m.startswith("sim.physics.") and m != name}
    done, active = set(), []

    def visit(node):
        assert node not in active, f"import cycle: {' -> '.join(active[active.index(node):] + [node])}"
        if node in done:
            return
        active.append(node)
        for nxt in graph.get(node, ()):
            visit(nxt)
        active.pop()
        done.add(node)

    for node in graph:
        visit(node)
