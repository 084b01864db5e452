"""Same scenario + seed = the same flight on any CPU: no BLAS and no SIMD-dispatched math in flight code.

Two proofs. (1) The source of every module that flies (sim, autopilot, shared code) makes no
matrix product (BLAS picks its kernel per CPU) and calls no numpy transcendental (np.exp on
AVX-512 differs from the scalar libm result in the last bit for ~5 % of inputs). (2) A flight
through the faults (sensors, EKF, AT2FBC, FDI, allocation, plant: the in-process pair) run with
numpy's CPU dispatch cut down to the x86-64 baseline gives the same bits as one with every
feature this CPU has.
"""
import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Tools that are not part of a flight (an LP for the feasibility report, its self-check).
NOT_FLIGHT = {"sim/feasibility.py", "sim/selfcheck.py"}
BLAS_NAMES = {"dot", "vdot", "matmul", "inner", "outer", "tensordot", "einsum", "kron", "linalg",
              "solve", "inv", "lstsq", "pinv", "cholesky", "svd", "eig", "eigh", "qr", "det"}
SIMD_MATH = {"exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "sin", "cos", "tan", "arcsin",
             "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh", "arcsinh", "arccosh", "arctanh",
             "power", "float_power", "cbrt", "hypot", "logaddexp", "logaddexp2", "angle", "unwrap"}


def flight_files():
    for pkg in ("sim", "autopilot", "mqshared"):
        for f in sorted((ROOT / pkg).rglob("*.py")):
            if str(f.relative_to(ROOT)) not in NOT_FLIGHT:
                yield f


def numpy_aliases(tree) -> set[str]:
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.asname or a.name for a in node.names if a.name == "numpy")
    return names


def violations(source: str) -> list[str]:
    tree = ast.parse(source)
    np_names = numpy_aliases(tree)
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.BinOp, ast.AugAssign)) and isinstance(node.op, ast.MatMult):
            bad.append(f"line {node.lineno}: matrix product '@'")
        elif isinstance(node, ast.Attribute) and node.attr in BLAS_NAMES:
            bad.append(f"line {node.lineno}: .{node.attr}")
        elif (isinstance(node, ast.Attribute) and node.attr in SIMD_MATH
              and isinstance(node.value, ast.Name) and node.value.id in np_names):
            bad.append(f"line {node.lineno}: numpy.{node.attr} (SIMD-dispatched per CPU)")
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] in ("numpy", "scipy"):
            hits = {a.name for a in node.names} & (BLAS_NAMES | SIMD_MATH)
            bad += [f"line {node.lineno}: from {node.module} import {h}" for h in sorted(hits)]
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            bad += [f"line {node.lineno}: imports {m}" for m in mods if m.split(".")[0] == "scipy"]
    return bad


def test_flight_code_makes_no_blas_call_and_no_simd_math():
    bad = [f"{f.relative_to(ROOT)} {v}" for f in flight_files() for v in violations(f.read_text())]
    assert not bad, bad


@pytest.mark.parametrize("source", [
    "import numpy as np\nc = a @ b\n", "import numpy as np\nx = np.dot(a, b)\n", "y = a.dot(b, out=c)\n",
    "import numpy as np\nnp.linalg.solve(a, b)\n", "import numpy as np\nnp.einsum('ij,ij->i', a, a)\n",
    "import numpy\ny = numpy.exp(x)\n", "from numpy import exp\n", "import scipy.linalg\n", "a @= b\n",
])
def test_checker_sees_each_kind(source):
    assert violations(source)


def test_checker_allows_scalar_math_and_elementwise_numpy():
    assert not violations("import math\nimport numpy as np\ny = math.exp(x) * np.sqrt(a) + (a * b).sum(axis=1)\n")


FLIGHT = """
import hashlib, math, sys
import numpy as np
from autopilot.settings import load_settings
from autopilot.vehicle import Vehicle
from ground.missions_format import load_mission
from mqharness.lockstep import LockstepPair
from mqshared.airframe import load_airframe
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import load_sim_config
from sim.faults import FaultEvent, FaultSchedule
x = np.linspace(-200.0, 0.0, 20001)
simd_exp = int((np.exp(x) != np.array([math.exp(v) for v in x.tolist()])).sum())
# Task 1 on noisy sensors, the EKF, AT2FBC and the FDI, through Task 1's faults (at 8 s here).
faults = FaultSchedule(tuple(FaultEvent(8.0, m, b) for m, b in ((1, 0.95), (2, 0.95), (5, 0.5))))
sim = build_simulation(load_sim_config(DEFAULT_CONFIG), load_airframe(DEFAULT_AIRFRAME), schedule=faults, seed=3)
vehicle = Vehicle(load_settings("at2fbc", "ekf", autostart_at_s=3.0))
assert vehicle.commander.set_mission(load_mission("configs/missions/task1_rectangle.yaml")).ok
pair, h = LockstepPair(sim, vehicle), hashlib.sha256()
while sim.time_usec < 14_000_000:
    pair.step(0.0)
    h.update(pair.last_datagram)          # what the sim sent: truth and sensors, as flown
    h.update(pair.last_answer)            # the vehicle's answer: its rotor commands
print(h.hexdigest(), simd_exp)
"""
# Every x86 feature numpy may dispatch on above the x86-64-v2 baseline.
ABOVE_BASELINE = ("AVX AVX2 F16C FMA3 AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL "
                  "AVX512_SPR X86_V3 X86_V4")


def _fly(extra_env: dict[str, str]) -> tuple[str, int]:
    """The flight's digest, and how many of 20001 np.exp values differ from math.exp."""
    env = {**os.environ, **extra_env}
    out = subprocess.run([sys.executable, "-c", FLIGHT], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    digest, simd_exp = out.stdout.split()
    return digest, int(simd_exp)


@pytest.mark.skipif(sys.platform != "linux" or os.uname().machine != "x86_64", reason="x86-64 dispatch only")
def test_a_faulty_flight_is_the_same_with_numpy_dispatch_cut_to_the_baseline():
    full = _fly({})
    base = _fly({"NPY_DISABLE_CPU_FEATURES": ABOVE_BASELINE})
    # With dispatch at the baseline numpy's exp is libm's: proof that the setting took effect.
    assert base[1] == 0, "numpy ignored NPY_DISABLE_CPU_FEATURES: the comparison proves nothing"
    assert full[0] == base[0], f"np.exp differs from libm on {full[1]} of 20001 values on this CPU"
