"""Where mq-view's messages come from: a live MAVLink link, or a recorded tlog played back.

Owns: one reading thread per source that feeds a FrameBuilder under a lock (the server's
event loop takes frames from it), the wall clocks of the view (link age, real-time factor
over the last RTF_WINDOW_S), and - live only - the requests a passive listener needs
(SIM_MOTn_LOSS, the mission) and the control commands, run in the reading thread so that
only one thread ever reads the link (ground/action.py waits for its ACK by reading).
Replay paces by the messages' own sim time: sim seconds / ``speed`` = wall seconds.

Must not: know HTTP or JSON (server.py), or draw.
"""
from __future__ import annotations

import collections
import queue
import threading
import time
from typing import Callable

from ground import action, failure, mission
from ground.connection import Connection
from ground.errors import GroundError
from ground.tlog import TlogReader
from ground.view.frames import FrameBuilder
from mqshared.mavlink_ids import SIM_COMPONENT, SYSTEM_ID, mavlink

RTF_WINDOW_S = 2.0
LOSS_POLL_S = 2.0           # live: ask the sim for SIM_MOTn_LOSS this often (it also broadcasts changes)
MISSION_RETRY_S = 10.0      # live: download the mission at most this often while the page has none
_MIN_SLEEP_S = 0.005


class Source:
    """A FrameBuilder behind a lock, fed by a thread; ``frame()`` is safe from any thread."""

    kind = "source"

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self.clock = clock                      # wall seconds (a test passes its own)
        self.builder = FrameBuilder()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._last_msg_wall: float | None = None
        self._rtf_samples: collections.deque = collections.deque()     # (wall s, sim t s, flight)
        self.ended = False
        self.error: str | None = None

    def push(self, msg) -> None:
        with self._lock:
            self.builder.feed(msg)
            if msg.get_srcSystem() == SYSTEM_ID:
                self._last_msg_wall = self.clock()

    def frame(self, texts_after: int = 0) -> dict:
        now = self.clock()
        with self._lock:
            flight = self.builder.state.flight
            t = self.builder.state.sim_time_s
            if t is not None:
                if self._rtf_samples and self._rtf_samples[-1][2] != flight:
                    self._rtf_samples.clear()
                self._rtf_samples.append((now, t, flight))
            while self._rtf_samples and now - self._rtf_samples[0][0] > RTF_WINDOW_S:
                self._rtf_samples.popleft()
            rtf = None
            if len(self._rtf_samples) >= 2 and (dw := self._rtf_samples[-1][0] - self._rtf_samples[0][0]) > 0.5:
                rtf = (self._rtf_samples[-1][1] - self._rtf_samples[0][1]) / dw
            age = None if self._last_msg_wall is None else now - self._last_msg_wall
            frame = self.builder.frame(age, rtf, texts_after)
        frame["source"] = self.kind
        frame["ended"] = self.ended
        frame["error"] = self.error
        return frame

    def begin(self) -> None:
        """A page is watching (the server calls this for every page that connects)."""

    def start(self) -> None:
        self._thread = threading.Thread(target=self._guarded, name=f"mq-view-{self.kind}", daemon=True)
        self._thread.start()

    def _guarded(self) -> None:
        try:
            self.run()
        except (GroundError, ValueError, OSError) as exc:
            self.error = str(exc)
        finally:
            self.ended = True

    def run(self) -> None:
        raise NotImplementedError

    def stop(self, timeout_s: float = 3.0) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)


class ReplaySource(Source):
    """Plays ``path`` at ``speed`` times its sim time (0 = as fast as it reads), from the
    moment the first page connects (begin()), so that nobody misses the start."""

    kind = "replay"

    def __init__(self, path: str, speed: float = 1.0) -> None:
        super().__init__()
        self.reader = TlogReader(path)          # ValueError for a missing file, before any serving
        self.speed = speed
        self._go = threading.Event()

    def begin(self) -> None:
        self._go.set()

    def run(self) -> None:
        while not self._go.wait(0.2):
            if self._stop.is_set():
                return
        wall0 = sim0 = None
        for _, msg in self.reader:
            if self._stop.is_set():
                return
            self.push(msg)
            t = self.builder.state.sim_time_s
            if self.speed <= 0 or t is None:
                continue
            if wall0 is None:
                wall0, sim0 = time.monotonic(), t
            ahead_s = wall0 + (t - sim0) / self.speed - time.monotonic()
            if ahead_s > _MIN_SLEEP_S and self._stop.wait(ahead_s):
                return


Reply = Callable[[dict], None]


class LiveSource(Source):
    """One more ground peer on ``url``: listens, polls what a listener cannot hear, runs commands."""

    kind = "live"

    def __init__(self, url: str) -> None:
        super().__init__()
        self.conn = Connection(url)              # ValueError / GroundError before any serving
        self.commands: queue.Queue = queue.Queue()

    def run(self) -> None:
        conn = self.conn
        conn.add_listener(self.push)
        conn.start_heartbeat()
        next_poll = next_mission = 0.0
        try:
            while not self._stop.is_set():
                conn.recv(0.05)
                now = time.monotonic()
                if self._last_msg_wall is None:
                    continue                     # no vehicle yet: nothing to ask
                if now >= next_poll:
                    next_poll = now + LOSS_POLL_S
                    self._request_losses()
                if now >= next_mission and self._mission_missing():
                    next_mission = now + MISSION_RETRY_S
                    self._download_mission()
                self._run_commands()
        finally:
            conn.close()

    def _request_losses(self) -> None:
        for m in failure.MOTORS:
            self.conn.send(mavlink.MAVLink_param_request_read_message(
                SYSTEM_ID, SIM_COMPONENT, f"SIM_MOT{m}_LOSS".encode(), -1))

    def _mission_missing(self) -> bool:
        with self._lock:
            s = self.builder.state
            return s.progress is not None and s.progress[1] not in (0, 0xFFFF) and len(s.items) < s.progress[1]

    def _download_mission(self) -> None:
        try:
            items = mission.download(self.conn)
        except GroundError:
            return                               # tried again in MISSION_RETRY_S
        with self._lock:
            self.builder.set_mission(items)

    def submit(self, request: dict, reply: Reply) -> None:
        """Queue a control request; ``reply(result)`` is called from the reading thread."""
        self.commands.put((request, reply))

    def _run_commands(self) -> None:
        while True:
            try:
                request, reply = self.commands.get_nowait()
            except queue.Empty:
                return
            reply(run_command(self.conn, request))


def _fault_inject(conn: Connection, req: dict) -> str:
    motor, beta = failure.check_motor(int(req["motor"])), failure.check_beta(float(req["loss"]))
    if beta == 1.0:
        failure.motor_off(conn, motor)
    else:
        failure.set_loss(conn, motor, beta)
    return f"motor {motor} loss {beta:g}"


def _fault_clear(conn: Connection, req: dict) -> str:
    motor = req.get("motor")
    failure.clear(conn, None if motor in (None, "", 0) else failure.check_motor(int(motor)))
    return "all motors healthy" if motor in (None, "", 0) else f"motor {motor} healthy"


COMMANDS: dict[str, Callable[[Connection, dict], str | None]] = {
    "arm": lambda conn, req: action.arm(conn),
    "mission_start": lambda conn, req: action.start_mission(conn),
    "rtl": lambda conn, req: action.rtl(conn),
    "land": lambda conn, req: action.land(conn),
    "fault_inject": _fault_inject,
    "fault_clear": _fault_clear,
}


def run_command(conn: Connection, request: dict) -> dict:
    """Run one control request through ground/action.py / failure.py; the result as the page shows it."""
    name = str(request.get("cmd"))
    func = COMMANDS.get(name)
    if func is None:
        return {"type": "ack", "cmd": name, "ok": False, "text": f"unknown command {name!r}"}
    try:
        detail = func(conn, request)
    except (KeyError, TypeError, ValueError) as exc:
        return {"type": "ack", "cmd": name, "ok": False, "text": f"bad request: {exc}"}
    except GroundError as exc:
        return {"type": "ack", "cmd": name, "ok": False, "text": str(exc)}
    return {"type": "ack", "cmd": name, "ok": True, "text": "ACCEPTED" + (f": {detail}" if detail else "")}
