"""Interval type-2 fuzzy logic systems for the adaptive controllers (paper Sec. 3).

Owns: a bank of identical-structure IT2 TSK systems with crisp adaptive
consequents theta (one system per control channel, all evaluated in one numpy
call), and the exact Karnik-Mendel (KM) end points of centre-of-sets type
reduction.

- Antecedents (Eq. 9): per input, ``n_mf`` Gaussian upper MFs with centres
  uniformly on [-1, 1] and a common standard deviation ``sigma``; the lower MF
  is ``lower_ratio`` x the upper one (0.8 in the paper). Inputs are divided by
  per-channel scales and clipped to [-1, 1] first, so the grid always covers them.
- Rules: the full grid, ``n_mf ** n_inputs`` rules (25 for 2 inputs and 5 MFs),
  rule index ``j1 * n_mf + j2`` (first input slowest). Product t-norm (Eq. 11),
  so the firing interval of every rule is ``[lower_ratio**n_inputs f, f]``.
- Type reduction (Eqs. 12-16): y_L is the minimum and y_R the maximum of the
  weighted average over all firing choices. With the consequents sorted, the
  optimum takes the upper firing for the k smallest (y_L) or the k largest (y_R)
  consequents for some switch point k in 0..N; evaluating all N+1 switch points
  with prefix sums gives the exact end points in one pass (what the iterative
  KM procedure converges to, without iterating).
- Output y = (y_L + y_R) / 2 = theta . alpha, with the basis vector
  alpha = (xi_L + xi_R) / 2 (Eq. 18), xi the normalised firing vector that
  achieves each end point, in rule order. alpha is the gradient the adaptive
  law theta' = gamma (s alpha - sigma theta) needs (Eq. 32).
- Degenerate input: when no rule fires (all upper firings 0, only possible with
  underflow or a caller's arrays), y = 0 and alpha = 0: the fuzzy term then
  contributes nothing and its adaptation stops, instead of producing NaN.

- Same bits on every CPU: no BLAS call (matrix products) and no numpy
  transcendental (np.exp is SIMD-dispatched per CPU); the exponentials are Python's
  math.exp, the prefix sums np.cumsum (sequential), the rest elementwise IEEE
  arithmetic (tests/test_determinism.py checks the module's source for both).

Units: inputs in the caller's units (scales carry the same units), outputs in
the units of theta. Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class KMResult:
    """Exact centre-of-sets end points, batched over the leading axis."""

    y_l: np.ndarray       # (C,)
    y_r: np.ndarray       # (C,)
    xi_l: np.ndarray      # (C, N) normalised firing giving y_l, rule order
    xi_r: np.ndarray      # (C, N)


def _exp(a: np.ndarray) -> np.ndarray:
    """Elementwise exp through math.exp (np.exp's result depends on the CPU's SIMD)."""
    return np.array([math.exp(v) for v in a.ravel().tolist()]).reshape(a.shape)


def _prefix_sums(x: np.ndarray) -> np.ndarray:
    """(rows, n+1) with [:, k] = sum of x[:, :k], summed left to right (np.cumsum)."""
    out = np.zeros((x.shape[0], x.shape[1] + 1))
    np.cumsum(x, axis=1, out=out[:, 1:])
    return out


def km_reduce(theta, f_lo, f_hi) -> KMResult:
    """Exact KM end points for crisp consequents ``theta`` and firing intervals.

    theta, f_lo, f_hi: arrays of shape (C, N) or (N,), with 0 <= f_lo <= f_hi.
    A problem whose upper firings are all zero returns y = 0 and xi = 0.
    """
    theta = np.atleast_2d(np.asarray(theta, dtype=float))
    lo = np.atleast_2d(np.asarray(f_lo, dtype=float))
    hi = np.atleast_2d(np.asarray(f_hi, dtype=float))
    c, n = theta.shape
    order = np.argsort(theta, axis=1, kind="stable")
    rows = np.arange(c)[:, None]
    th, lo_s, hi_s = theta[rows, order], lo[rows, order], hi[rows, order]
    res = _switch_points(th, lo_s, hi_s)
    y_l, y_r, w_l, w_r = res
    xi_l = np.empty_like(w_l)
    xi_r = np.empty_like(w_r)
    xi_l[rows, order] = w_l
    xi_r[rows, order] = w_r
    return KMResult(y_l, y_r, xi_l, xi_r)


def _switch_points(th, lo, hi):
    """End points and normalised weights for consequents sorted along axis 1."""
    c, n = th.shape
    g = hi - lo
    pref = _prefix_sums(np.concatenate((g, g * th)))   # (2C, N+1)
    pg, pgt = pref[:c], pref[c:]
    tl = lo.sum(axis=1)[:, None]
    tlt = (lo * th).sum(axis=1)[:, None]
    # y_L(k): the k smallest consequents take the upper firing.
    den_l = tl + pg
    num_l = tlt + pgt
    # y_R(k): the k smallest take the lower firing, the rest the upper.
    den_r = tl + pg[:, -1:] - pg
    num_r = tlt + pgt[:, -1:] - pgt
    with np.errstate(divide="ignore", invalid="ignore"):
        cand_l = np.where(den_l > 0.0, num_l / den_l, np.inf)
        cand_r = np.where(den_r > 0.0, num_r / den_r, -np.inf)
    k_l = cand_l.argmin(axis=1)
    k_r = cand_r.argmax(axis=1)
    ar = np.arange(n)
    r = np.arange(c)
    fired = den_l[r, -1] > 0.0
    y_l = np.where(fired, cand_l[r, k_l], 0.0)
    y_r = np.where(fired, cand_r[r, k_r], 0.0)
    w_l = np.where(ar < k_l[:, None], hi, lo)
    w_r = np.where(ar < k_r[:, None], lo, hi)
    scale_l = np.where(fired, 1.0 / np.where(fired, den_l[r, k_l], 1.0), 0.0)
    scale_r = np.where(fired, 1.0 / np.where(fired, den_r[r, k_r], 1.0), 0.0)
    return y_l, y_r, w_l * scale_l[:, None], w_r * scale_r[:, None]


class IT2FuzzyBank:
    """C interval type-2 systems on the same grid, evaluated together.

    ``evaluate(x, theta)`` returns (y, alpha): y (C,) the crisp outputs and
    alpha (C, N) the basis vectors, y = sum(theta * alpha, axis=1).
    ``evaluate_normalised(u, theta)`` is the same computation for the 250 Hz
    loop: inputs already scaled and clipped, y as a list and alpha in the
    bank's own buffer (see there).

    The fast path uses the structure of Eq. (9) with the product t-norm: every
    firing interval is [r f, f] with one r = lower_ratio**n_inputs, and the
    right end point of theta is minus the left end point of -theta. So the
    four channels and both end points are eight rows of ONE left-end problem,
    sorted once and prefix-summed once. The firing f of a rule is the product,
    input by input in order, of the n_mf * n_inputs membership values per channel
    (math.exp of k (u - c)^2, k = -1 / (2 sigma^2)); sigma >= 0.1 and n_inputs <= 3
    keep each product above exp(-600), so a rule always fires and nothing underflows.
    Every step writes into arrays allocated here (a numpy call costs ~0.5 us
    whatever its size, an allocation more): ~25 calls per evaluation.
    """

    def __init__(self, scales, n_mf: int = 5, sigma: float = 0.25, lower_ratio: float = 0.8):
        scales = np.asarray(scales, dtype=float)
        if scales.ndim != 2 or scales.shape[1] > 3 or np.any(scales <= 0.0):
            raise ValueError("scales must be a (channels, 1..3 inputs) array of positive numbers")
        if n_mf < 2 or sigma < 0.1 or not 0.0 < lower_ratio <= 1.0:
            raise ValueError("need n_mf >= 2, sigma >= 0.1 and 0 < lower_ratio <= 1")
        c, n_in = scales.shape
        self.n_channels, self.n_inputs, self.n_mf = c, n_in, n_mf
        n = n_mf ** n_in
        self.sigma = float(sigma)
        self.lower_ratio = float(lower_ratio)
        self.centres = np.linspace(-1.0, 1.0, n_mf)
        self._scales = scales
        # 1 / scale per input, channel by channel (what normalise() multiplies by).
        self.inv_scales = tuple((1.0 / scales).ravel().tolist())
        k = -0.5 / (self.sigma * self.sigma)
        self._k = k
        self._centres = tuple(self.centres.tolist())
        r = self.lower_ratio ** n_in
        # Upper firings are 1/r times the lower ones: weights f (lower) or f/r (upper).
        self._rho = 1.0 / r - 1.0
        self._facs = np.array([1.0, 1.0 + self._rho])     # weight factor of a lower / upper rule
        # Work arrays and the views of them each step uses: a numpy call on small
        # arrays costs ~0.3 us (more from a cold cache), plus ~0.4 us to allocate its
        # result or to broadcast, so the steps write into these and share calls.
        self._f2 = np.empty((2 * c, n))                    # firings, both end rows
        self._mu = np.empty((c, n_in, n_mf))               # membership values
        self._mu_flat = self._mu.reshape(-1)
        # f2 as (2, C, n_mf, .., n_mf): rule index j1 * n_mf + j2 (first input slowest) in C order,
        # and the membership of input i broadcast along every other input's axis.
        self._f_grid = self._f2.reshape((2, c) + (n_mf,) * n_in)
        self._mu_axes = [self._mu[:, i].reshape((c,) + (1,) * i + (n_mf,) + (1,) * (n_in - 1 - i))
                         for i in range(n_in)]
        self._t2 = np.zeros((2, c, n))                     # [+theta (y_L rows); -theta (y_R rows)]
        self.theta = self._t2[0]
        self._t2_rows = self._t2.reshape(2 * c, n)
        self._off_rules = np.repeat(np.arange(2 * c)[:, None] * n, n, axis=1)
        self._idx = np.empty((2 * c, n), dtype=np.intp)
        self._buf = np.empty((4 * c, n))                   # [f; f t2] in sorted order
        self._fs, self._fts = self._buf[:2 * c], self._buf[2 * c:]
        self._ts = np.empty((2 * c, n))
        self._cs = np.empty((4 * c, n))                    # running sums of _buf
        self._total = self._cs[:, -1:]
        self._pref = np.empty((4 * c, n + 1))              # [den; num] per switch point
        self._pref_0, self._pref_k = self._pref[:, :1], self._pref[:, 1:]
        self._den, self._num = self._pref[:2 * c], self._pref[2 * c:]
        self._cand = np.empty((2 * c, n + 1))
        self._off_cand = np.arange(2 * c) * (n + 1)
        self._best = np.empty(2 * c, dtype=np.intp)
        self._y2 = np.empty(2 * c)
        self._y2_col = self._y2[:, None]
        self._dsel = np.empty(2 * c)
        self._dsel_col = self._dsel[:, None]
        self._mask = np.empty((2 * c, n), dtype=np.intp)    # 1 = upper (an index into _facs)
        self._w = np.empty((2 * c, n))
        self._w_l, self._w_r = self._w[:c], self._w[c:]
        self._alpha2 = np.empty((c, n))

    def normalise(self, x) -> np.ndarray:
        """Inputs divided by their scales and clipped to [-1, 1], shape (C, n_inputs)."""
        u = np.asarray(x, dtype=float).reshape(self.n_channels, self.n_inputs) / self._scales
        return np.clip(u, -1.0, 1.0)

    def upper_firing(self, x) -> np.ndarray:
        """True upper firing strength of every rule, shape (C, N) (Eqs. 9, 11)."""
        u = self.normalise(x)
        grid = np.indices((self.n_mf,) * self.n_inputs).reshape(self.n_inputs, -1)
        d = u[:, :, None] - self.centres[grid][None, :, :]   # (C, n_inputs, N)
        return _exp(self._k * (d * d).sum(axis=1))

    def lower_firing(self, x) -> np.ndarray:
        """Lower firing: product of lower MFs = lower_ratio**n_inputs x upper."""
        return self.upper_firing(x) * self.lower_ratio ** self.n_inputs

    def evaluate(self, x, theta):
        """Crisp outputs y (C,) and basis vectors alpha (C, N) for inputs x, theta (C, N).

        theta is copied into ``self.theta`` (see evaluate_normalised)."""
        x = np.asarray(x, dtype=float).ravel().tolist()
        if len(x) != len(self.inv_scales):
            raise ValueError(f"need {len(self.inv_scales)} inputs, got {len(x)}")
        u = [v * s for v, s in zip(x, self.inv_scales)]
        # Clipped as np.clip would (a NaN stays NaN).
        u = [-1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in u]
        ends, alpha2 = self.evaluate_normalised(u, theta)
        c = self.n_channels
        return np.array([0.5 * (ends[i] - ends[i + c]) for i in range(c)]), 0.5 * alpha2

    def evaluate_normalised(self, u, theta):
        """evaluate() on inputs already divided by their scales and clipped to [-1, 1].

        u: C * n_inputs floats, channel by channel. theta: (C, N); pass
        ``self.theta``, the bank's own consequent array (the caller adapts it in
        place), to save a copy: any other array is copied into it.
        Returns (ends, alpha2), the halvings left to the caller (who scales anyway;
        alpha is a normal number, see the class doc, so scaling by 2 is exact):
        ends, a list of 2C floats: y_L of each channel, then -y_R of each channel,
        so y_i = 0.5 * (ends[i] - ends[i + C]); alpha2 = 2 alpha = xi_L + xi_R, (C, N),
        the bank's own buffer, overwritten by the next call (scale it in place).
        """
        self._firings(u)
        f2, t2 = self._f2, self._t2_rows
        if theta is not self.theta:
            np.copyto(self.theta, theta)
        np.negative(self.theta, out=self._t2[1])
        idx = self._idx
        np.add(t2.argsort(axis=1, kind="stable"), self._off_rules, out=idx)
        fs, fts = self._fs, self._fts
        f2.take(idx, out=fs, mode="clip")
        t2.take(idx, out=self._ts, mode="clip")
        np.multiply(fs, self._ts, out=fts)
        # Row k of pref: weighted sums with the k smallest sorted rules upper,
        # total + rho * (sum of the first k), from one left-to-right running sum.
        cs = self._cs
        self._buf.cumsum(axis=1, out=cs)
        np.copyto(self._pref_0, self._total)
        np.multiply(cs, self._rho, out=self._pref_k)
        np.add(self._pref_k, self._total, out=self._pref_k)
        cand = self._cand
        np.divide(self._num, self._den, out=cand)
        best = self._best
        cand.argmin(axis=1, out=best)
        best += self._off_cand
        cand.take(best, out=self._y2, mode="clip")
        self._den.take(best, out=self._dsel, mode="clip")
        # Normalised weights in rule order: upper for the rules below the end point.
        w = self._w
        np.less(t2, self._y2_col, out=self._mask)
        self._facs.take(self._mask, out=w, mode="clip")
        np.multiply(f2, w, out=w)
        np.divide(w, self._dsel_col, out=w)
        np.add(self._w_l, self._w_r, out=self._alpha2)
        return self._y2.tolist(), self._alpha2

    def _firings(self, u) -> None:
        """Firings of every rule into both halves of _f2: per channel, the product over
        inputs (in order) of the membership values math.exp(k (u - c)^2)."""
        k, exp, cen = self._k, math.exp, self._centres
        self._mu_flat[:] = [exp(k * (v - cm) * (v - cm)) for v in u for cm in cen]
        grid, axes = self._f_grid, self._mu_axes
        if len(axes) == 1:
            np.copyto(grid, axes[0])
            return
        np.multiply(axes[0], axes[1], out=grid)
        for mu in axes[2:]:
            np.multiply(grid, mu, out=grid)
