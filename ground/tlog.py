"""Telemetry logs (.tlog): record and read, in the standard layout.

Owns: the file format MAVProxy, QGroundControl, mavlogdump and pymavlink use:
per message an 8-byte big-endian timestamp (microseconds since the Unix epoch,
wall clock, when the ground station saw it) followed by the raw MAVLink frame.
Sim time is inside the messages (time_boot_ms / time_usec); the wall stamp is
only the record time.

Reading parses with the development dialect (mqshared.mavlink_ids), skipping
corrupt frames (counted) without giving up on the rest of the file.

Must not: know what the messages mean (that is ground/flightlog.py).
"""
from __future__ import annotations

import struct
import threading
import time
from pathlib import Path
from typing import Collection, Iterator

from mqshared.hil_codec import Decoder
from mqshared.mavlink_ids import mavlink

_STAMP = struct.Struct(">Q")
_V2_MAGIC = mavlink.PROTOCOL_MARKER_V2
_V1_MAGIC = mavlink.PROTOCOL_MARKER_V1


class TlogWriter:
    """Append raw MAVLink frames with a wall-clock stamp; safe to share between threads."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        try:
            self._file = open(self.path, "wb")
        except OSError as exc:
            raise ValueError(f"{self.path}: cannot write the log ({exc.strerror})") from None
        self._lock = threading.Lock()
        self.count = 0

    def write(self, frame: bytes, time_usec: int | None = None) -> None:
        stamp = int(time.time() * 1e6) if time_usec is None else int(time_usec)
        with self._lock:
            if self._file.closed:
                return
            self._file.write(_STAMP.pack(stamp) + bytes(frame))
            self.count += 1

    def write_datagram(self, data: bytes) -> None:
        """One record per MAVLink frame of a datagram (a sender may pack several),
        all with the same stamp; bytes that are not a whole frame are dropped."""
        stamp = _STAMP.pack(int(time.time() * 1e6))
        records = [stamp + data[i:j] for i, j in _frame_spans(data)]
        with self._lock:
            if not self._file.closed:
                self._file.write(b"".join(records))
                self.count += len(records)

    def close(self) -> None:
        with self._lock:
            self._file.close()

    def __enter__(self) -> "TlogWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _frame_length(data: bytes, start: int) -> int | None:
    """Length of the MAVLink frame at ``start``, or None if no frame starts there."""
    if start + 2 > len(data):
        return None
    magic = data[start]
    if magic == _V2_MAGIC and start + 3 <= len(data):
        signed = data[start + 2] & mavlink.MAVLINK_IFLAG_SIGNED
        return 12 + data[start + 1] + (mavlink.MAVLINK_SIGNATURE_BLOCK_LEN if signed else 0)
    if magic == _V1_MAGIC:
        return 8 + data[start + 1]
    return None


def _frame_spans(data: bytes) -> list[tuple[int, int]]:
    """(start, end) of each whole MAVLink frame laid end to end in ``data``."""
    spans, i, n = [], 0, len(data)
    while i < n:
        length = _frame_length(data, i)
        if length is None or i + length > n:
            break
        spans.append((i, i + length))
        i += length
    return spans


class TlogReader:
    """Iterate ``(record_time_usec, message)`` over a tlog; ``bad_frames`` counts what was skipped.

    ``decode``, when given, is the set of message ids to build: frames of other
    messages are checked all the same (a corrupt one is skipped and counted) but come
    as a mqshared.hil_codec.FrameHeader, at about a third of the cost of a message
    (2.5-3 against 7-9 us).
    """

    def __init__(self, path: str | Path, decode: Collection[int] | None = None):
        self.path = Path(path)
        try:
            self._data = self.path.read_bytes()
        except FileNotFoundError:
            raise ValueError(f"{self.path}: file not found") from None
        except OSError as exc:
            raise ValueError(f"{self.path}: cannot read ({exc.strerror})") from None
        self._decode = None if decode is None else frozenset(decode)
        self.bad_frames = 0

    def __iter__(self) -> Iterator[tuple[int, object]]:
        data, i, n = self._data, 0, len(self._data)
        wanted = self._decode
        # Each record holds one whole frame: decode it directly (CRC checked), at about
        # a third of the cost of pymavlink's parse_buffer() (7-10 against 22-25 us a frame).
        decoder = Decoder()
        header = decoder.header
        stamp_len = _STAMP.size
        while i + stamp_len < n:
            start = i + stamp_len
            length = _frame_length(data, start)
            end = start + (length or 0)
            if length is None or end > n:
                # Not a record boundary: resynchronise one byte further on.
                self.bad_frames += 1
                i += 1
                continue
            frame = data[start:end]
            try:
                # The id of a MAVLink 2 frame is bytes 7-9 (a MAVLink 1 frame is always built).
                if wanted is not None and frame[0] == _V2_MAGIC and \
                        frame[7] | frame[8] << 8 | frame[9] << 16 not in wanted:
                    msg = header(frame)
                else:
                    msg = decoder(frame)
            except mavlink.MAVError:
                self.bad_frames += 1
                i += 1
                continue
            yield _STAMP.unpack_from(data, i)[0], msg
            i = end


def read_tlog(path: str | Path, decode: Collection[int] | None = None) -> list:
    """All messages of a tlog in record order (ValueError if it is missing or holds none);
    with ``decode``, the messages of other ids as FrameHeaders (see TlogReader)."""
    reader = TlogReader(path, decode)
    messages = [msg for _, msg in reader]
    if not messages:
        raise ValueError(f"{path}: no MAVLink messages in the file")
    return messages
