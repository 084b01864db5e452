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



def test_the_named_value_frames_are_pymavlinks_messages():
    """The autopilot's NAMED_VALUE streams, framed from their fields (Framer.pack_fields via
    autopilot/link/step_telemetry.py), are the bytes of the pymavlink messages, sequence included."""
    from autopilot.link.fdi_telemetry import EFF_NAMES, effectiveness_frames
    from autopilot.link.step_telemetry import U_NAMES, control_frames
    from autopilot.topics import Wrench
    ours = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    ref = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    ours.seq = ref.seq = 253                       # wraps within the test
    framer = Framer(ours)
    wrench = Wrench(14.7, -0.0, 1e-30, float("nan"))
    frames = control_frames(framer, 2**32 + 5, wrench) + effectiveness_frames(framer, 7, (1.2, 0.5, -0.1, 1, 0, 0.25))
    expected = []
    for name, value in zip(U_NAMES, (14.7, -0.0, 1e-30, float("nan"))):
        expected.append(mavlink.MAVLink_named_value_float_message(5, name, value).pack(ref))
        ref.seq = (ref.seq + 1) % 256
    for name, value in zip(EFF_NAMES, (1.0, 0.5, 0.0, 1.0, 0.0, 0.25)):
        expected.append(mavlink.MAVLink_named_value_float_message(7, name, value).pack(ref))
        ref.seq = (ref.seq + 1) % 256
    assert frames == expected and ours.seq == ref.seq


def test_the_allocation_frames_are_pymavlinks_messages():
    from autopilot.allocation import Allocator
    from autopilot.link.step_telemetry import UNALLOCATED_NAMES, allocation_frames
    from autopilot.settings import load_settings
    from autopilot.topics import Wrench
    allocation = Allocator(load_settings("at2fbc", "ekf").airframe).allocate(Wrench(60.0, 3.0, -0.2, 0.05))
    mask = sum(1 << i for i, sat in enumerate(allocation.saturated) if sat)
    assert mask, "this wrench should saturate a rotor"
    u = allocation.unallocated
    messages = [mavlink.MAVLink_named_value_float_message(9, n, v)
                for n, v in zip(UNALLOCATED_NAMES, (u.thrust_n, u.roll_nm, u.pitch_nm, u.yaw_nm))]
    messages.append(mavlink.MAVLink_named_value_int_message(9, b"MOT_SAT", mask))
    ref = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    expected = []
    for msg in messages:
        expected.append(msg.pack(ref))
        ref.seq += 1
    ours = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    assert allocation_frames(Framer(ours), 9, allocation) == expected


def _same(a, b) -> bool:
    """Equal, NaN equal to NaN, objects compared by their attributes."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (a != a and b != b)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if hasattr(a, "__dict__") and not isinstance(a, type):
        return type(a) is type(b) and _same(sorted(vars(a).items()), sorted(vars(b).items()))
    return a == b


@pytest.mark.parametrize("cls", MESSAGE_CLASSES, ids=lambda c: c.msgname)
def test_decoder_builds_what_pymavlinks_decode_builds(cls):
    """Every message of the dialect, random fields: hil_codec.Decoder gives the same object as
    MAVLink.decode (class, fields, header, buffers), and refuses a corrupted frame as it does."""
    rng = random.Random(cls.id + 7)
    mav = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    ours, ref = hil_codec.Decoder(), mavlink.MAVLink(None)
    for _ in range(5):
        frame = _random_message(cls, rng).pack(mav)
        expected = ref.decode(bytearray(frame))
        assert _same(ours(frame), expected)
        assert ours.header(frame) == (cls.id, expected.get_seq(), SYSTEM_ID, AUTOPILOT_COMPONENT)
        bad = bytearray(frame)
        bad[-3] ^= 0x55                                  # payload (or header) byte flipped: CRC fails
        with pytest.raises(mavlink.MAVError):
            ours(bytes(bad))
        with pytest.raises(mavlink.MAVError):            # a header is checked as a message is
            ours.header(bytes(bad))


def test_decoder_hands_mavlink1_and_unknown_ids_to_pymavlink():
    v1 = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
    frame = mavlink.MAVLink_heartbeat_message(2, 3, 4, 5, 6, 3).pack(v1, force_mavlink1=True)
    msg = hil_codec.Decoder()(frame)
    assert msg.get_type() == "HEARTBEAT" and msg.custom_mode == 5
    unknown = bytearray(mavlink.MAVLink_heartbeat_message(2, 3, 4, 5, 6, 3).pack(v1))
    unknown[7:10] = (0xFFFFF0).to_bytes(3, "little")       # an id the dialect does not have
    assert hil_codec.Decoder()(bytes(unknown)).get_type() == "UNKNOWN_16777200"
    assert hil_codec.Decoder().header(frame) == (0, 0, SYSTEM_ID, AUTOPILOT_COMPONENT)
