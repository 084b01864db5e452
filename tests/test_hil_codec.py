"""mqshared/hil_codec.py's fast paths give pymavlink's bytes exactly."""
from __future__ import annotations

import random

import pytest
from pymavlink.generator.mavcrc import x25crc

from mqshared import hil_codec
from mqshared.hil_codec import Framer
from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SYSTEM_ID, mavlink

_INT_RANGES = {"int8_t": (-2**7, 2**7 - 1), "uint8_t": (0, 2**8 - 1), "int16_t": (-2**15, 2**15 - 1),
               "uint16_t": (0, 2**16 - 1), "int32_t": (-2**31, 2**31 - 1), "uint32_t": (0, 2**32 - 1),
               "int64_t": (-2**63, 2**63 - 1), "uint64_t": (0, 2**64 - 1)}
MESSAGE_CLASSES = sorted(mavlink.mavlink_map.values(), key=lambda c: c.id)


def _value(rng: random.Random, ftype: str, n: int):
    """A random value of one field: zeros often, so payloads end in zeros (truncation)."""
    if ftype == "char":                            # shorter strings are zero-padded on the wire
        return bytes(rng.choice(b"abcXYZ_019") for _ in range(rng.randint(0, n or 1)))
    if ftype in ("float", "double"):
        one = lambda: rng.choice((0.0, -0.0, rng.uniform(-1e3, 1e3), float("nan"), 1e-30))   # noqa: E731
    else:
        lo, hi = _INT_RANGES[ftype]
        one = lambda: rng.choice((0, 0, lo, hi, rng.randint(lo, hi)))   # noqa: E731
    return [one() for _ in range(n)] if n else one()


def _random_message(cls, rng: random.Random):
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths))
    return cls(*(_value(rng, t, lengths[name]) for name, t in zip(cls.fieldnames, cls.fieldtypes)))


def test_crc_is_pymavlinks():
    rng = random.Random(1)
    for n in list(range(0, 40)) + [280, 1400]:
        buf = bytes(rng.randrange(256) for _ in range(n))
        assert hil_codec._crc16(buf) == x25crc(buf).crc


@pytest.mark.parametrize("cls", MESSAGE_CLASSES, ids=lambda c: c.msgname)
def test_framer_pack_is_pymavlinks_pack(cls):
    """Every message of the dialect, random fields (zeros, extremes, NaN, short strings):
    Framer.pack(msg) == msg.pack(mav) byte for byte, and the sequence advances as pymavlink's does."""
    rng = random.Random(cls.id)
    ours = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    ref = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    ours.seq = ref.seq = 254                       # wraps within the loop
    framer = Framer(ours)
    for _ in range(5):
        msg = _random_message(cls, rng)
        expected = msg.pack(ref)
        ref.seq = (ref.seq + 1) % 256
        assert framer.pack(msg) == expected
        assert ours.seq == ref.seq
