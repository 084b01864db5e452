"""AT2FBC's coupled surfaces (Eqs. 23-24) in NED: the linearised closed loop is Hurwitz, the wrong signs are not.

Near hover in NED, x_h'' = -g theta and y_h'' = +g phi (DESIGN 4 erratum 1). The
test linearises the real controller (finite differences of AT2FBC.update, fuzzy
and robust terms switched off) around hover, closes it with that linear plant and
checks the eigenvalues; and checks the surface polynomial directly.
"""
import dataclasses

import numpy as np
import pytest

from autopilot.control import make_controller
from autopilot.settings import load_gains
from conftest import ROOT as REPO_ROOT
from autopilot.topics import Reference, StateEstimate
from mqshared.airframe import load_airframe
from mqshared.rotations import quat_from_euler

NOMINAL = load_airframe(REPO_ROOT / "configs" / "autopilot" / "nominal_airframe.yaml")
G = NOMINAL.gravity_m_s2
IX, IY, _ = NOMINAL.inertia_kg_m2


def static_law(gains):
    """The AT2FBC law without its adaptive parts (gamma = 0, k2 = 0): a fixed state feedback."""
    g = dataclasses.replace(gains, gamma_theta=0.0, gamma_k=0.0, k2_init=0.0, model_terms=1)
    return make_controller("at2fbc", NOMINAL, g)


def torque(ctl, axis, z):
    """U3 (axis 'x') or U2 (axis 'y') for the state z = (e, e', angle, angle')."""
    e, de, a, da = z
    p, v, eul, rates = [0.0, 0.0, -3.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    i, j = (0, 1) if axis == "x" else (1, 0)
    p[i] += e
    v[i] += de
    eul[j], rates[j] = a, da
    est = StateEstimate(0, tuple(p), tuple(v), quat_from_euler(*eul), tuple(eul), tuple(rates), tuple(rates))
    ref = Reference(0, (0.0, 0.0, -3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)
    u = ctl.update(0.0, 0.004, est, ref)
    return u.pitch_nm if axis == "x" else u.roll_nm


def closed_loop_eigs(gains, axis):
    ctl = static_law(gains)
    h = 1e-6
    k = np.array([(torque(ctl, axis, h * np.eye(4)[n]) - torque(ctl, axis, -h * np.eye(4)[n])) / (2 * h)
                  for n in range(4)])
    b, inertia = (-G, IY) if axis == "x" else (G, IX)
    a = np.array([[0, 1, 0, 0], [0, 0, b, 0], [0, 0, 0, 1], [0, 0, 0, 0]], dtype=float)
    a[3] += k / inertia
    return np.linalg.eigvals(a)


@pytest.mark.parametrize("axis", ["x", "y"])
def test_default_surfaces_give_a_hurwitz_loop(axis):
    g = load_gains("at2fbc")
    eig = sorted(closed_loop_eigs(g, axis), key=lambda z: z.real)
    # reaching at -k1 (the rate loop), then the surface's own roots (test_surface_polynomial)
    assert eig[0].real == pytest.approx(-g.k1_phi, rel=0.01)
    assert np.max(np.real(eig)) < -0.9


def test_wrong_signs_are_unstable():
    g = load_gains("at2fbc")
    # The naive "all c > 0" choice for theta/x (the paper's convention) in NED:
    naive_theta = dataclasses.replace(g, c1_theta=-g.c1_theta, c2_theta=-g.c2_theta)
    assert np.max(closed_loop_eigs(naive_theta, "x").real) > 0.5
    # and the phi/y channel with the signs of the paper's own (z-up) y equation:
    paper_phi = dataclasses.replace(g, c1_phi=-g.c1_phi, c2_phi=-g.c2_phi)
    assert np.max(closed_loop_eigs(paper_phi, "y").real) > 0.5


@pytest.mark.parametrize("channel", ["theta", "phi"])
def test_surface_polynomial(channel):
    """On s = 0: e''' + c3 e'' + b c1 e' + b c2 e = 0 (DESIGN 4 erratum 2)."""
    g = load_gains("at2fbc")
    c1, c2, c3 = (getattr(g, f"c{i}_{channel}") for i in (1, 2, 3))
    b = -G if channel == "theta" else G
    roots = sorted(np.roots([1.0, c3, b * c1, b * c2]), key=lambda z: (z.real, z.imag))
    # the documented roots of p^3 + 7.5 p^2 + 12 p + 8 (configs/controllers/at2fbc.yaml)
    assert np.allclose(roots, [-5.6173, -0.9414 - 0.7335j, -0.9414 + 0.7335j], atol=1e-3)
    flipped = np.roots([1.0, c3, -b * c1, -b * c2])
    assert np.sum(flipped.real > 0) == 1                         # one unstable root (Descartes)
