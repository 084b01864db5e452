"""The decision per rotor: healthy, degraded or lost, from the effectiveness estimate, with hysteresis.

Owns: the TU Delft rule (Sun et al., T-RO 2021): with k_i ~ N(k_hat, sigma^2),
a rotor is LOST when P(k < k_lost) > p_enter and DEGRADED when
P(k < k_degraded) > p_enter (and not lost), each held for ``confirm_s`` before it
is declared. It goes back (lost -> degraded -> healthy) only when the
probability has stayed below ``p_leave`` for ``release_s``: a decision does not
flicker with the estimate's noise. P(k < t) = Phi((t - k_hat) / sigma), with
sigma at least ``sigma_floor`` (a filter that has seen little is not believed
more than that). Decisions are made only while the estimator updates (the
caller passes estimates; time in integer microseconds of sim time).

Must not: import pymavlink, sockets, clocks or files, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from mqshared.airframe import N_ROTORS


class RotorHealth(str, Enum):
    HEALTHY = "healthy"
    DEGRADED = "degraded"
    LOST = "lost"


_RANK = {RotorHealth.HEALTHY: 0, RotorHealth.DEGRADED: 1, RotorHealth.LOST: 2}


@dataclass(frozen=True)
class DecisionConfig:
    k_lost: float = 0.25            # TU Delft's threshold
    k_degraded: float = 0.85        # beta above 0.15
    p_enter: float = 0.9
    p_leave: float = 0.5
    confirm_s: float = 0.012        # one estimator window at 250 Hz
    release_s: float = 1.0
    sigma_floor: float = 0.02


@dataclass(frozen=True, slots=True)
class Decision:
    """A change of one rotor's health (motor 1..6) at ``time_usec``."""

    time_usec: int
    motor: int
    health: RotorHealth
    previous: RotorHealth
    k: float


def prob_below(threshold: float, k_hat: float, sigma: float) -> float:
    """P(k < threshold) for k ~ N(k_hat, sigma^2)."""
    return 0.5 * math.erfc((k_hat - threshold) / (sigma * math.sqrt(2.0)))


class RotorDecisions:
    """Feed ``update`` with each EffectivenessEstimate; it returns the decisions that changed."""

    def __init__(self, config: DecisionConfig | None = None):
        self.config = config or DecisionConfig()
        self.reset()

    def reset(self) -> None:
        self.health = [RotorHealth.HEALTHY] * N_ROTORS
        self._since = [None] * N_ROTORS        # when the candidate state was first seen
        self._candidate = [RotorHealth.HEALTHY] * N_ROTORS

    def update(self, est) -> list[Decision]:
        cfg = self.config
        out = []
        t = est.time_usec
        for i in range(N_ROTORS):
            k, sigma = est.k[i], max(est.sigma[i], cfg.sigma_floor)
            p_lost = prob_below(cfg.k_lost, k, sigma)
            p_deg = prob_below(cfg.k_degraded, k, sigma)
            now = self.health[i]
            if p_lost > cfg.p_enter:
                want, hold = RotorHealth.LOST, cfg.confirm_s
            elif p_deg > cfg.p_enter:
                want, hold = RotorHealth.DEGRADED, cfg.confirm_s
            else:
                want, hold = now, 0.0
            if _RANK[want] < _RANK[now] or want is now:
                # going back needs the probability of the present state below p_leave, held
                p_now = p_lost if now is RotorHealth.LOST else p_deg
                if now is not RotorHealth.HEALTHY and p_now < cfg.p_leave:
                    want = RotorHealth.DEGRADED if now is RotorHealth.LOST and p_deg > cfg.p_leave \
                        else RotorHealth.HEALTHY
                    hold = cfg.release_s
                else:
                    want = now
            if want is now:
                self._since[i] = None
                continue
            if self._candidate[i] is not want or self._since[i] is None:
                self._candidate[i], self._since[i] = want, t
            if (t - self._since[i]) * 1e-6 + 1e-9 >= hold:
                out.append(Decision(t, i + 1, want, now, k))
                self.health[i] = want
                self._since[i] = None
        return out

    @property
    def any_fault(self) -> bool:
        return any(h is not RotorHealth.HEALTHY for h in self.health)
