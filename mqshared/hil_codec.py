"""Fast MAVLink 2 framing and splitting for the HIL link's per-step messages.

Owns: the wire layout of HIL_SENSOR, HIL_GPS, HIL_STATE_QUATERNION and
HIL_ACTUATOR_CONTROLS (ids, crc_extra and field order taken from pymavlink's
generated classes), ``Framer.frame`` (one frame from a packed payload),
``Framer.pack`` (any pymavlink message object, as ``msg.pack(mav)``: the
autopilot's telemetry, several frames per step; ``pack_fields`` the same from field
values), ``Decoder`` (its inverse for
whole frames, as ``MAVLink.decode``: the ground station's flight logs) and
``split`` (pick those messages out of a datagram as plain tuples, everything
else left for pymavlink). Both ends of the lockstep link use it: the sim to
frame sensors and read actuator controls, the autopilot the other way round.
They exist for speed only: pymavlink's generic pack/parse costs several times
more, and these run 250 times per sim second on each side. The bytes are
identical to pymavlink's (tests/test_sim_codec.py, tests/test_hil_codec.py).

MAVLink 2 frame (mavlink-devguide, "Serialization"): 0xFD, payload length,
incompat flags, compat flags, seq, sysid, compid, 24-bit msgid, payload with
trailing zero bytes removed (at least one byte kept), CRC-16/MCRF4XX over
everything after the magic plus the message's crc_extra. Signed frames are not
produced, and are handed to pymavlink when received.
"""
from __future__ import annotations

import struct
from operator import attrgetter
from typing import NamedTuple

from pymavlink.generator import mavcrc

from mqshared.mavlink_ids import mavlink

# The header after the magic byte (the part the CRC covers): length, incompat and
# compat flags, seq, sysid, compid, 24-bit msgid.
_HEADER = struct.Struct("<BBBBBBHB")
_CRC = struct.Struct("<H")
_MAGIC = mavlink.PROTOCOL_MARKER_V2
_MAGIC_BYTE = bytes((_MAGIC,))
_SIGNED = mavlink.MAVLINK_IFLAG_SIGNED
_SIGNATURE_LEN = mavlink.MAVLINK_SIGNATURE_BLOCK_LEN

# CRC-16/MCRF4XX of a frame's body + crc_extra. pymavlink's x25crc object wraps
# fastcrc's function when that is installed; calling the function itself (its initial
# value is 0xFFFF, as x25crc's) saves the wrapper's Python calls, ~1 us on each of the
# ~4 frames per step.
if mavcrc.mcrf4xx is not None:
    _crc16 = mavcrc.mcrf4xx
else:
    def _crc16(buf: bytes) -> int:
        return mavcrc.x25crc(buf).crc


class Kind:
    """One message type's wire facts, and its payload from a pymavlink message object."""

    def __init__(self, cls):
        self.id = cls.id
        self.crc_extra = bytes((cls.crc_extra,))
        self.struct = cls.unpacker          # wire order, extensions included
        self.id_low, self.id_high = cls.id & 0xFFFF, cls.id >> 16
        # What the generated pack() sends, in wire order: each field's attribute, but the
        # raw bytes given for a char[] field (its attribute is the decoded str), and the
        # first n elements of an n-element array.
        names, lengths = [], []
        for name, n in zip(cls.ordered_fieldnames, cls.array_lengths):
            char = cls.fieldtypes[cls.fieldnames.index(name)] == "char"
            names.append(f"_{name}_raw" if char else name)
            lengths.append(0 if char else n)
        self._values = attrgetter(*names)
        self._single = len(names) == 1
        self._array_lengths = tuple(lengths) if any(lengths) else None

    def payload(self, msg) -> bytes:
        """The payload ``msg.pack()`` would frame (all fields, trailing zeros kept)."""
        values = self._values(msg)
        if self._single:
            values = (values,)
        if self._array_lengths is not None:
            flat = []
            for value, n in zip(values, self._array_lengths):
                if n:
                    flat.extend(value[:n])
                else:
                    flat.append(value)
            values = flat
        return self.struct.pack(*values)


HIL_SENSOR = Kind(mavlink.MAVLink_hil_sensor_message)
HIL_STATE_QUATERNION = Kind(mavlink.MAVLink_hil_state_quaternion_message)
HIL_GPS = Kind(mavlink.MAVLink_hil_gps_message)
HIL_ACTUATOR_CONTROLS = Kind(mavlink.MAVLink_hil_actuator_controls_message)


class Framer:
    """Frames payloads with the ids and the sequence counter of a pymavlink MAVLink object."""

    def __init__(self, mav):
        self.mav = mav

    def frame(self, kind: Kind, payload: bytes) -> bytes:
        payload = payload.rstrip(b"\x00") or b"\x00"
        mav = self.mav
        seq = mav.seq
        mav.seq = (seq + 1) % 256
        body = _HEADER.pack(len(payload), 0, 0, seq, mav.srcSystem, mav.srcComponent,
                            kind.id_low, kind.id_high) + payload
        return _MAGIC_BYTE + body + _CRC.pack(_crc16(body + kind.crc_extra))

    def pack_fields(self, kind: Kind, *wire_values) -> bytes:
        """A frame of ``kind`` from its field values in wire order (a char[] field as bytes),
        the bytes ``pack`` gives for the same message, without building the pymavlink message
        object (~2 us less a message in flight: the autopilot's NAMED_VALUE streams, about one a step)."""
        return self.frame(kind, kind.struct.pack(*wire_values))

    def pack(self, msg) -> bytes:
        """Any pymavlink message object as ``msg.pack(mav)`` frames it, then the next
        sequence number: the same bytes (unsigned; no link of ours signs), without
        pymavlink's generic framing (~10 us a message against ~4 us here)."""
        kind = _KINDS.get(type(msg))
        if kind is None:
            kind = _KINDS[type(msg)] = Kind(type(msg))
        return self.frame(kind, kind.payload(msg))


_KINDS: dict[type, Kind] = {}           # Framer.pack's Kind per message class, built on first use


def split(data: bytes, kinds: dict[int, Kind]) -> tuple[list[tuple[int, tuple, bytes]], bytes]:
    """Decode every valid unsigned frame of ``kinds`` (by message id) in a datagram.

    Returns ([(msg_id, field tuple in wire order, the frame's bytes), ...] in
    datagram order, rest), where ``rest`` holds every other frame, and anything
    malformed or with a bad CRC, for pymavlink to parse (and count). The frame's
    bytes let a router forward it unchanged (sender ids and sequence kept).
    """
    found = []
    rest = []
    i, n = 0, len(data)
    while i < n:
        if data[i] != _MAGIC or i + 10 > n:
            rest.append(data[i:])
            break
        plen, incompat = data[i + 1], data[i + 2]
        end = i + 12 + plen + (_SIGNATURE_LEN if incompat & _SIGNED else 0)
        if end > n:
            rest.append(data[i:])
            break
        kind = kinds.get(data[i + 7] | (data[i + 8] << 8) | (data[i + 9] << 16))
        if kind is not None and incompat == 0 and plen <= kind.struct.size:
            body = data[i + 1:i + 10 + plen]
            if _crc16(body + kind.crc_extra) == _CRC.unpack_from(data, i + 10 + plen)[0]:
                found.append((kind.id, kind.struct.unpack(
                    data[i + 10:i + 10 + plen] + bytes(kind.struct.size - plen)), data[i:end]))
            else:
                rest.append(data[i:end])
        else:
            rest.append(data[i:end])
        i = end
    return found, b"".join(rest)


class FrameHeader(NamedTuple):
    """A whole frame checked as Decoder checks it (length, CRC) but whose message was not
    built (Decoder.header): who sent it, in which order, and what it was."""

    msg_id: int
    seq: int
    src_system: int
    src_component: int


class Decoder:
    """One whole frame -> the pymavlink message object ``MAVLink.decode`` makes of it.

    For an unsigned MAVLink 2 frame of a known message the object is built here (same
    class, fields, header, buffers) at about two thirds of its cost (7-10 against
    12-16 us a frame; parse_buffer takes 22-25): a flight log holds tens of thousands.
    MAVLink 1, signed and unknown frames go to pymavlink's own decode. A bad length or
    CRC raises mavlink.MAVError, as it does. ``header`` checks a frame the same way
    without building its message (2.5-3 us), for a reader that has no use for its fields.
    """

    def __init__(self):
        self._mav = mavlink.MAVLink(None)
        self._plans: dict[int, tuple] = {}

    def __call__(self, frame: bytes):
        checked = self._check(frame)
        if checked is None:
            return self._mav.decode(bytearray(frame))
        (cls, _, unpacker, fields_of), (mlen, incompat, compat, seq, sysid, compid, msg_id, crc) = checked
        size = unpacker.size
        payload = frame[10:10 + mlen]
        values = unpacker.unpack(payload + bytes(size - mlen) if mlen < size else payload[:size])
        msg = cls(*fields_of(values))
        buf = bytearray(frame)
        msg._msgbuf, msg._payload, msg._crc = buf, buf[6:-2], crc     # as pymavlink sets them
        msg._header = mavlink.MAVLink_header(msg_id, incompat, compat, mlen, seq, sysid, compid)
        return msg

    def header(self, frame: bytes) -> FrameHeader:
        """The checked header of a whole frame (raises mavlink.MAVError where __call__ does)."""
        checked = self._check(frame)
        if checked is None:
            msg = self._mav.decode(bytearray(frame))
            return FrameHeader(msg.get_msgId(), msg.get_seq(), msg.get_srcSystem(), msg.get_srcComponent())
        _, (_, _, _, seq, sysid, compid, msg_id, _) = checked
        return FrameHeader(msg_id, seq, sysid, compid)

    def _check(self, frame: bytes):
        """(decode plan, header fields and CRC) of a valid unsigned MAVLink 2 frame of a
        known message; None for one pymavlink must decode; MAVError if it is corrupt."""
        if len(frame) < 12 or frame[0] != _MAGIC or frame[2] != 0:
            return None
        mlen, incompat, compat, seq, sysid, compid, id_low, id_high = _HEADER.unpack_from(frame, 1)
        msg_id = id_low | id_high << 16
        plan = self._plans.get(msg_id)
        if plan is None:
            cls = mavlink.mavlink_map.get(msg_id)
            if cls is None:
                return None
            plan = self._plans[msg_id] = _decode_plan(cls)
        if mlen != len(frame) - 12:
            raise mavlink.MAVError(f"invalid MAVLink message length: got {len(frame) - 12}, expected {mlen}")
        crc = _CRC.unpack_from(frame, 10 + mlen)[0]
        if _crc16(frame[1:10 + mlen] + plan[1]) != crc:
            raise mavlink.MAVError(f"invalid MAVLink CRC in msgID {msg_id}")
        return plan, (mlen, incompat, compat, seq, sysid, compid, msg_id, crc)


def _decode_plan(cls) -> tuple:
    """How MAVLink.decode turns ``cls``'s unpacked wire tuple into constructor arguments:
    fields from wire order back to declaration order, arrays as lists, strings cut at
    their trailing NULs."""
    starts = [sum(cls.lengths[:order]) for order in range(len(cls.lengths))]
    picks = []
    for order, ftype in zip(cls.orders, cls.fieldtypes):
        char = ftype == "char"          # one bytes element on the wire, whatever its length
        picks.append((starts[order], 1 if char else cls.lengths[order], char))
    if all(n == 1 and not char for _, n, char in picks):
        index = tuple(start for start, _, _ in picks)
        return cls, bytes((cls.crc_extra,)), cls.unpacker, lambda t: [t[i] for i in index]

    def fields_of(t):
        return [t[s].rstrip(b"\x00") if char else t[s] if n == 1 else list(t[s:s + n])
                for s, n, char in picks]
    return cls, bytes((cls.crc_extra,)), cls.unpacker, fields_of
