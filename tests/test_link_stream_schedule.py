"""StreamScheduler.due (a heap of next times) gives what scanning every stream each call gives."""
import random

from autopilot.link import telemetry
from autopilot.link.streams import StreamScheduler

IDS = sorted(telemetry.BUILDERS)


class ScanningScheduler:
    """The reference: every enabled stream looked at on every call, in the order of sending."""

    def __init__(self, s: StreamScheduler):
        self.s = s
        self.next = {m: None for m in s._interval}
        self.last_t = None

    def due(self, t: int) -> tuple[list[int], int]:
        if self.last_t is not None and t < self.last_t:
            self.next = {m: None for m in self.next}
        self.last_t = t
        out, soonest = [], None
        for m, interval in self.s._interval.items():
            if interval <= 0:
                continue
            if self.next[m] is None:
                phase = self.s._stagger[m] % interval
                self.next[m] = phase + interval * -(-(t - phase) // interval)
            if t >= self.next[m]:
                out.append(m)
                self.next[m] += interval
                if self.next[m] <= t:
                    self.next[m] = t + interval
            soonest = self.next[m] if soonest is None else min(soonest, self.next[m])
        return out, soonest if soonest is not None else t + 1_000_000


def test_the_heap_schedule_is_the_scanning_one_through_restarts_retunes_and_jumps():
    for seed in range(40):
        rng = random.Random(seed)
        s = StreamScheduler(streamable=set(telemetry.BUILDERS))
        ref = ScanningScheduler(s)
        t = rng.choice((0, 4000, 123456))
        for _ in range(2000):
            r = rng.random()
            if r < 0.01:            # SET_MESSAGE_INTERVAL: disable, default, or a new rate
                m = rng.choice(IDS)
                s.set_interval(m, rng.choice((-1, 0, 4000, 20000, 7000, 1_000_000)))
                ref.next[m] = None
            elif r < 0.013:
                t = max(0, t - rng.choice((4000, 10_000_000)))     # a sim restart
            elif r < 0.016:
                t += 3_333_333                                      # a jump ahead
            expected, soonest = ref.due(t)
            assert s.due(t) == expected and s.next_due_us == soonest
            t += rng.choice((4000, 4000, 1000, 8000))
