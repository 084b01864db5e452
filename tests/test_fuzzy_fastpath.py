"""The fuzzy bank's buffered fast path (autopilot/control/fuzzy.py) equals the plain algorithm bit for bit.

The closed loop amplifies a last-bit difference in y or alpha into a different
flight (measured: a 1e-15 relative change of y moves the Task 1 IAE by up to
7 %), so the speed-ups must not change one rounding. ``plain`` below is the
algorithm in plain Python floats, rule by rule, in the order the bank promises
(and which no CPU feature can change): membership math.exp(k (u - c)^2), the
rule firing their product input by input, consequents [theta; -theta] sorted
stably per row, running sums left to right, the smallest candidate, normalised
weights, alpha = (xi_L + xi_R) / 2.
"""
import itertools
import math

import numpy as np
import pytest

from autopilot.control.fuzzy import IT2FuzzyBank


def _left_end(f, t, rho):
    """One left-end problem: weights f (lower) or (1 + rho) f (upper), consequents t."""
    order = sorted(range(len(t)), key=t.__getitem__)
    tot_f = tot_ft = 0.0
    run_f, run_ft = [], []
    for j in order:
        tot_f += f[j]
        tot_ft += f[j] * t[j]
        run_f.append(tot_f)
        run_ft.append(tot_ft)
    den = [tot_f] + [rho * v + tot_f for v in run_f]
    num = [tot_ft] + [rho * v + tot_ft for v in run_ft]
    cand = [a / b for a, b in zip(num, den)]
    best = min(range(len(cand)), key=cand.__getitem__)
    y = cand[best]
    w = [f[j] * ((1.0 + rho) if t[j] < y else 1.0) / den[best] for j in range(len(t))]
    return y, w


def plain(scales, n_mf, sigma, lower_ratio, x, theta):
    """y (C,) and alpha (C, N) by the bank's algorithm in plain floats."""
    scales = np.asarray(scales, dtype=float)
    c, n_in = scales.shape
    k = -0.5 / (sigma * sigma)
    cen = np.linspace(-1.0, 1.0, n_mf).tolist()
    rho = 1.0 / lower_ratio ** n_in - 1.0
    inv = (1.0 / scales).ravel().tolist()
    u = [min(max(v * s, -1.0), 1.0) for v, s in zip(np.ravel(x).tolist(), inv)]
    ys, alphas = [], []
    for ch in range(c):
        mu = [[math.exp(k * (u[ch * n_in + i] - cm) * (u[ch * n_in + i] - cm)) for cm in cen]
              for i in range(n_in)]
        f = []
        for idx in itertools.product(range(n_mf), repeat=n_in):   # first input slowest
            v = mu[0][idx[0]]
            for i in range(1, n_in):
                v = v * mu[i][idx[i]]
            f.append(v)
        th = theta[ch].tolist()
        y_l, w_l = _left_end(f, th, rho)
        neg_y_r, w_r = _left_end(f, [-v for v in th], rho)
        ys.append(0.5 * (y_l - neg_y_r))
        alphas.append([(a + b) * 0.5 for a, b in zip(w_l, w_r)])
    return np.array(ys), np.array(alphas)


def same_bits(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def problems(rng, c, n_in, n_mf, count):
    """Random inputs (some beyond the scales, some exactly 0) and consequents
    (spread, rounded into ties, all zero as after reset, or partly tied)."""
    n = n_mf ** n_in
    for k in range(count):
        x = rng.normal(size=c * n_in) * rng.choice([0.0, 0.01, 1.0, 10.0])
        if k % 5 == 4:
            x[::2] = 0.0
        theta = rng.normal(size=(c, n)) * rng.choice([1e-6, 1.0, 100.0])
        if k % 5 == 1:
            theta = np.round(theta)
        elif k % 5 == 2:
            theta = np.zeros((c, n))
        elif k % 5 == 3:
            theta[:, ::3] = theta[:, 1:2]
        yield x, theta


@pytest.mark.parametrize("c,n_in,n_mf,sigma,lower_ratio", [
    (4, 2, 5, 0.25, 0.8),      # the AT2FBC bank
    (4, 2, 5, 0.1, 0.3),
    (4, 2, 5, 2.0, 1.0),
    (1, 2, 5, 0.6, 0.8),
    (3, 1, 7, 0.3, 0.5),
    (2, 3, 3, 0.4, 0.9),
])
def test_evaluate_is_the_plain_algorithm_bit_for_bit(c, n_in, n_mf, sigma, lower_ratio):
    rng = np.random.default_rng(17)
    scales = rng.uniform(0.2, 5.0, (c, n_in))
    bank = IT2FuzzyBank(scales, n_mf=n_mf, sigma=sigma, lower_ratio=lower_ratio)
    for x, theta in problems(rng, c, n_in, n_mf, 400):
        y_ref, alpha_ref = plain(scales, n_mf, sigma, lower_ratio, x, theta)
        y, alpha = bank.evaluate(x, theta)
        assert same_bits(y, y_ref) and same_bits(alpha, alpha_ref)


def test_fast_path_on_the_banks_own_theta_equals_evaluate():
    """What the AT2FBC calls: scaled, clipped inputs, theta kept in bank.theta, halvings left out."""
    rng = np.random.default_rng(18)
    scales = np.array([[5.0, 2.0], [0.5, 2.0], [0.5, 2.0], [np.pi, 2.0]])
    bank, other = IT2FuzzyBank(scales), IT2FuzzyBank(scales)
    for x, theta in problems(rng, 4, 2, 5, 300):
        y_ref, alpha_ref = other.evaluate(x, theta)
        u = [min(max(v * s, -1.0), 1.0) for v, s in zip(x.tolist(), bank.inv_scales)]
        bank.theta[...] = theta
        ends, alpha2 = bank.evaluate_normalised(u, bank.theta)
        y = [0.5 * (ends[i] - ends[i + 4]) for i in range(4)]
        assert same_bits(y, y_ref) and same_bits(0.5 * alpha2, alpha_ref)
        assert same_bits(bank.theta, theta)          # read, not changed


def test_fast_path_copies_a_foreign_theta_and_reuses_its_buffer():
    bank = IT2FuzzyBank(np.ones((4, 2)))
    theta = np.random.default_rng(19).normal(size=(4, 25))
    u = [0.1, -0.2, 0.3, 0.0, -1.0, 1.0, 0.5, -0.5]
    ends, alpha2 = bank.evaluate_normalised(u, theta)
    assert same_bits(bank.theta, theta)
    ends_again, alpha2_again = bank.evaluate_normalised(u, bank.theta)
    assert ends_again == ends and alpha2_again is alpha2
    with pytest.raises(ValueError):
        bank.evaluate(np.zeros(7), theta)
