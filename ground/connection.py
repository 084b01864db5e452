"""The ground station's MAVLink connection: the only module that uses pymavlink's mavutil.

Owns: opening a mavutil link (default ``udpin:127.0.0.1:14550``, where the vehicle
sends its telemetry; ``udpout:127.0.0.1:14580`` talks to the vehicle's listening
port instead), our GCS identity (system 255, MAV_COMP_ID_MISSIONPLANNER), the
1 Hz GCS HEARTBEAT thread, reading with bounded waits, the latest message of each
kind per source component, the STATUSTEXTs seen (so a refusal can be explained),
and optional recording of everything sent and received into a .tlog.

Every wait is bounded and its Timeout names what it waited for. MAVLink 2 and the
development dialect (mqshared.mavlink_ids) are forced before mavutil is imported.
Wall time only: the ground station is on the person's clock.

Must not: know the meaning of commands or missions (action.py, mission.py do).
"""
from __future__ import annotations

import os

os.environ["MAVLINK20"] = "1"
# mavutil loads this dialect when imported: ours (mqshared/mavlink_ids.py, loaded anyway)
# instead of its default "all", ~70 ms of start-up for every mq-gcs and mq-scenario run.
os.environ.setdefault("MAVLINK_DIALECT", "development")

import socket  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from typing import Callable, Iterable  # noqa: E402

from pymavlink import mavutil  # noqa: E402

from ground.errors import GroundError, Timeout  # noqa: E402
from ground.statustext import TextAssembler  # noqa: E402
from ground.tlog import TlogWriter  # noqa: E402
from mqshared.mavlink_ids import (  # noqa: E402
    AUTOPILOT_COMPONENT, GCS_COMPONENT, GCS_PORT, GCS_SYSTEM_ID, LOOPBACK, MAVLINK_VERSION, SYSTEM_ID, mavlink,
    parse_endpoint)

DEFAULT_URL = f"udpin:{LOOPBACK}:{GCS_PORT}"
_RAW_RCVBUF = 4 << 20      # bytes; the kernel caps it at net.core.rmem_max
_URL_KINDS = ("udpin:", "udpout:", "udp:", "tcp:", "tcpin:")


class Connection:
    """A link to system 1 (vehicle component 1, sim component 25)."""

    def __init__(self, url: str = DEFAULT_URL, tlog: TlogWriter | None = None,
                 system_id: int = GCS_SYSTEM_ID, component_id: int = GCS_COMPONENT):
        if not url.startswith(_URL_KINDS) or url.count(":") != 2:
            raise ValueError(f"{url!r}: expected udpin:HOST:PORT, udpout:HOST:PORT or tcp:HOST:PORT")
        # the port must be 1..65535 (udpin: 0 = any free one, see local_port): one line, not a traceback
        parse_endpoint(url.split(":", 1)[1], listen=url.startswith("udpin:"))
        try:
            self._link = mavutil.mavlink_connection(url, source_system=system_id,
                                                    source_component=component_id,
                                                    dialect="development", autoreconnect=False)
        except OSError as exc:
            hint = " (is another ground station using it?)" if "in use" in str(exc) else ""
            raise GroundError(f"cannot open {url}: {exc.strerror or exc}{hint}") from None
        self.url = url
        self.system_id = system_id
        self.tlog = tlog
        self._send_lock = threading.Lock()
        self._latest: dict[tuple[int, str], object] = {}
        self._texts: list[tuple[int, str]] = []        # (component, whole text) from system 1
        self._assembler = TextAssembler()
        self._listeners: list[Callable[[object], None]] = []
        self._stop = threading.Event()
        self._heartbeat: threading.Thread | None = None
        self._raw_buffer_set = False

    @property
    def local_port(self) -> int:
        """The UDP port this end is bound to (the one chosen for udpin:HOST:0)."""
        return self._link.port.getsockname()[1]

    # ---- sending --------------------------------------------------------------------
    def send(self, msg) -> None:
        with self._send_lock:
            self._link.mav.send(msg)
            if self.tlog is not None:
                self.tlog.write(msg.get_msgbuf())

    def _gcs_heartbeat(self):
        return mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID,
                                                 0, 0, mavlink.MAV_STATE_ACTIVE, MAVLINK_VERSION)

    def start_heartbeat(self, period_s: float = 1.0) -> None:
        """Send our HEARTBEAT now and every ``period_s`` (wall) until close()."""
        if self._heartbeat is not None:
            return

        def run() -> None:
            while not self._stop.is_set():
                self.send(self._gcs_heartbeat())
                self._stop.wait(period_s)

        self._heartbeat = threading.Thread(target=run, name="gcs-heartbeat", daemon=True)
        self._heartbeat.start()

    # ---- receiving ------------------------------------------------------------------
    def add_listener(self, listener: Callable[[object], None]) -> None:
        """Call ``listener(msg)`` for every message received (in the reading thread)."""
        self._listeners.append(listener)

    def remove_listener(self, listener: Callable[[object], None]) -> None:
        self._listeners.remove(listener)

    def recv(self, timeout_s: float):
        """The next message (any source), or None after ``timeout_s`` of silence."""
        deadline = time.monotonic() + timeout_s
        while True:
            msg = self._link.recv_msg()
            if msg is not None:
                if msg.get_type() == "BAD_DATA":
                    continue
                self._note(msg)
                return msg
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            self._link.select(min(remaining, 0.05))

    def _note(self, msg) -> None:
        if self.tlog is not None:
            self.tlog.write(msg.get_msgbuf())
        if msg.get_srcSystem() == SYSTEM_ID:
            kind = msg.get_type()
            self._latest[(msg.get_srcComponent(), kind)] = msg
            if kind == "STATUSTEXT" and (text := self._assembler.feed(msg)) is not None:
                self._texts.append((msg.get_srcComponent(), text))
        for listener in self._listeners:
            listener(msg)

    def pump(self, duration_s: float) -> None:
        """Read (and cache) everything that arrives during ``duration_s``."""
        deadline = time.monotonic() + duration_s
        while (remaining := deadline - time.monotonic()) > 0:
            self.recv(remaining)

    def wait_for(self, types: str | Iterable[str], condition: Callable[[object], bool] | None = None,
                 timeout_s: float = 3.0, what: str | None = None, component: int | None = None):
        """The first message of ``types`` from system 1 (and ``component``) meeting ``condition``.

        Raises Timeout("no <what> from system 1 [component c] within <t> s").
        """
        kinds = {types} if isinstance(types, str) else set(types)
        deadline = time.monotonic() + timeout_s
        while (remaining := deadline - time.monotonic()) > 0:
            msg = self.recv(remaining)
            if (msg is None or msg.get_type() not in kinds or msg.get_srcSystem() != SYSTEM_ID
                    or (component is not None and msg.get_srcComponent() != component)):
                continue
            if condition is None or condition(msg):
                return msg
        who = f"system {SYSTEM_ID}" + (f" component {component}" if component is not None else "")
        raise Timeout(f"no {what or '/'.join(sorted(kinds))} from {who} on {self.url} within {timeout_s:g} s")

    def wait_heartbeat(self, timeout_s: float = 10.0):
        """The vehicle's (component 1) HEARTBEAT; the Timeout is the classic "vehicle not answering"."""
        try:
            return self.wait_for("HEARTBEAT", timeout_s=timeout_s, component=AUTOPILOT_COMPONENT)
        except Timeout:
            raise Timeout(f"no HEARTBEAT from system {SYSTEM_ID} on {self.url} within {timeout_s:g} s") from None

    def latest(self, kind: str, component: int = AUTOPILOT_COMPONENT):
        """The last ``kind`` message received from (1, component), or None."""
        return self._latest.get((component, kind))

    def text_mark(self) -> int:
        return len(self._texts)

    def texts_since(self, mark: int, component: int | None = None) -> list[str]:
        return [t for c, t in self._texts[mark:] if component is None or c == component]

    def reason_since(self, mark: int, component: int | None = None, wait_s: float = 0.3) -> str | None:
        """The newest STATUSTEXT since ``mark``, waiting up to ``wait_s`` for one to arrive."""
        deadline = time.monotonic() + wait_s
        while not self.texts_since(mark, component) and (remaining := deadline - time.monotonic()) > 0:
            self.recv(remaining)
        texts = self.texts_since(mark, component)
        if texts:
            return texts[-1]
        partial = self._assembler.pending(SYSTEM_ID, component) if component is not None else []
        return partial[-1] if partial else None

    def record_raw(self, period_s: float) -> int:
        """Sleep ``period_s``, then write every datagram waiting to the tlog without
        parsing it. A scenario run receives ~10^4 messages per wall second: parsing them,
        or waking up for each, would take CPU from the pair (2 cores, both in lockstep),
        so this wakes at a fixed rate and drains the socket buffer (enlarged for it).
        A datagram may carry several frames: each becomes its own record.
        Returns how many datagrams were recorded."""
        sock = self._link.port
        if not self._raw_buffer_set:
            self._raw_buffer_set = True
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, _RAW_RCVBUF)
        time.sleep(period_s)
        count = 0
        while True:
            try:
                data, _ = sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                continue
            if self.tlog is not None:
                self.tlog.write_datagram(data)
            count += 1
        return count

    def close(self) -> None:
        self._stop.set()
        if self._heartbeat is not None:
            self._heartbeat.join(timeout=2.0)
        with self._send_lock:
            self._link.close()

    def __enter__(self) -> "Connection":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
