"""A MAVLink 2 link over one UDP socket, shared by the sim and the autopilot.

Owns: one non-blocking UDP socket, one pymavlink MAVLink codec (its sequence
number and source ids), and bounded waits for datagrams. Each datagram is
parsed on its own (UDP keeps message boundaries), so a truncated or garbled
datagram cannot poison the next one; it only increments ``bad_packets``.
A datagram may carry several MAVLink messages.

Addressing: ``peer`` None means "reply to whoever sent last" (``follow_sender``
stays True); a given peer is fixed. Sending with no peer drops the message.
Socket errors (a peer that went away, an unreachable address) are swallowed,
never raised: a link must survive its peer restarting (the peer's silence is
what the programs' timeouts report).

Binds 127.0.0.1 by default. Every wait has a timeout.
"""
from __future__ import annotations

import os
import select
import socket
import time

from mqshared.mavlink_ids import LOOPBACK, mavlink

_MAX_DATAGRAM = 65535
# pymavlink's robust parser returns these for garbage or for ids outside the dialect
_NOT_MESSAGES = (mavlink.MAVLink_bad_data, mavlink.MAVLink_unknown)


def parse_datagram(mav, data: bytes) -> tuple[list, bool]:
    """(every valid message of our dialect in ``data``, whether anything was bad).

    A datagram is parsed on its own: a truncated frame left in pymavlink's buffer
    is dropped with its datagram, so it cannot poison the next one.
    """
    try:
        msgs = mav.parse_buffer(data) or []
    except Exception:           # pymavlink raises assorted errors on hostile input
        msgs = [None]
    good = [m for m in msgs if m is not None and not isinstance(m, _NOT_MESSAGES)]
    bad = len(good) != len(msgs) or mav.buf_len() > 0
    if mav.buf_len() > 0:
        mav.buf = bytearray()
        mav.buf_index = 0
        mav.expected_length = mavlink.HEADER_LEN_V1 + 2
    return good, bad


class UdpLink:
    def __init__(self, bind=(LOOPBACK, 0), peer=None, system_id: int = 1, component_id: int = 1):
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._sock.bind(tuple(bind))
        except OSError:
            self._sock.close()
            raise
        self._sock.setblocking(False)
        self.local_address: tuple[str, int] = self._sock.getsockname()
        self.peer: tuple[str, int] | None = tuple(peer) if peer is not None else None
        self.follow_sender = peer is None
        self.last_sender: tuple[str, int] | None = None
        self.mav = mavlink.MAVLink(None, system_id, component_id)
        self.mav.robust_parsing = True
        self.bad_packets = 0

    def pack(self, msg) -> bytes:
        """Frame ``msg`` with this link's ids and next sequence number (to batch datagrams)."""
        data = msg.pack(self.mav)
        self.mav.seq = (self.mav.seq + 1) % 256
        return data

    def send(self, msg) -> None:
        """Pack ``msg`` and send it to the peer (dropped, without using a sequence number, if none)."""
        if self.peer is not None:
            self.send_bytes(self.pack(msg))

    def send_to(self, data: bytes, address: tuple[str, int]) -> None:
        """Send ``data`` to ``address`` (one of several peers); errors are swallowed."""
        try:
            self._sock.sendto(data, address)
        except OSError:
            pass

    def send_bytes(self, data: bytes) -> None:
        if self.peer is None:
            return
        try:
            self._sock.sendto(data, self.peer)
        except OSError:
            pass

    def spin_until_readable(self, spin_s: float) -> bool:
        """Busy-poll up to ``spin_s`` for a datagram (True when one is waiting).

        Why: in lockstep the two programs hand the CPU back and forth every
        step; a process that sleeps in select() is woken 50-150 us later on
        this kind of VM, one that polls sees the datagram within a few us
        (bench/pair.py measures both). A short spin before the bounded
        select keeps that latency off the critical path while the peer is
        computing; after ``spin_s`` the caller sleeps as usual. Each poll
        yields the core (sched_yield) so that a third process, e.g. a log
        recorder, runs on it instead of preempting the peer mid-step.
        """
        sock = self._sock
        end = time.perf_counter() + spin_s
        while True:
            if select.select((sock,), (), (), 0.0)[0]:
                return True
            if time.perf_counter() >= end:
                return False
            os.sched_yield()

    def recv_datagrams(self, timeout_s: float, max_count: int = 0, spin_s: float = 0.0
                       ) -> list[tuple[bytes, tuple[str, int]]]:
        """Wait up to ``timeout_s`` (the first ``spin_s`` of it busy-polling) for the
        socket to be readable, then drain it.

        Returns (data, sender) pairs, possibly empty (timeout, or only errors).
        ``max_count`` > 0 stops after that many datagrams (a caller that has just
        seen the socket readable saves the final would-block call).
        """
        if spin_s > 0.0 and self.spin_until_readable(min(spin_s, timeout_s)):
            timeout_s = 0.0
        if timeout_s > 0.0:
            ready, _, _ = select.select((self._sock,), (), (), timeout_s)
            if not ready:
                return []
        out = []
        while not max_count or len(out) < max_count:
            try:
                data, addr = self._sock.recvfrom(_MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                continue        # an error queued by an earlier send (e.g. ICMP port unreachable)
            out.append((data, addr))
        if out:
            self.last_sender = out[-1][1]
            if self.follow_sender:
                self.peer = self.last_sender
        return out

    def parse(self, data: bytes) -> list:
        """Every valid message of our dialect in one datagram; anything else counts as bad."""
        good, bad = parse_datagram(self.mav, data)
        self.bad_packets += bad
        return good

    def recv(self, timeout_s: float) -> list:
        """Wait up to ``timeout_s`` for datagrams, drain all ready ones, return their messages."""
        msgs = []
        for data, _ in self.recv_datagrams(timeout_s):
            msgs.extend(self.parse(data))
        return msgs

    def fileno(self) -> int:
        return self._sock.fileno()

    def close(self) -> None:
        self._sock.close()

    def __enter__(self) -> "UdpLink":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
