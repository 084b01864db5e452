"""The autopilot program's I/O loop: two UDP links, the wall clock, signals.

Owns: the sockets (mqshared/udp_link.py) of the HIL link (to the sim, default
127.0.0.1:4560) and the ground link (telemetry to --gcs, default
127.0.0.1:14550; listening on --gcs-listen, default 127.0.0.1:14580), the
set of ground peers (the configured one plus whoever talks to us, forgotten
after PEER_TIMEOUT_S of silence), the wall clock handed to the vehicle, and
printing its one-line notices. All flight logic is in autopilot/vehicle.py.
Every wait is a bounded select().
"""
from __future__ import annotations

import gc
import select
import signal
import sys
import time

from autopilot.settings import VehicleSettings
from autopilot.vehicle import Outbox, Vehicle
from mqshared.udp_link import UdpLink

PEER_TIMEOUT_S = 30.0
_TICK_S = 0.02           # wall-time housekeeping period (protocol retries, link health)
SPIN_S = 0.0005
DATAGRAM_MAX = 1400      # bytes
# Telemetry frames wait (wall time) to fill a datagram: in lockstep flat out one step's
# telemetry is ~100 bytes every ~0.3 ms, and a datagram per step would wake every
# listener thousands of times a second on the same two cores the pair runs on.
# Answers to the ground (mission and parameter protocols, command ACKs) are not held:
# a ground tool waits for each one (a mission upload is a reply per item).
GCS_HOLD_S = 0.01
GCS_FILL = 1000          # bytes: send once this much is waiting


def _datagrams(frames: list[bytes]) -> list[bytes]:
    """Frames packed into as few datagrams of at most DATAGRAM_MAX bytes as they fit.

    One step's telemetry is several frames; a datagram each would cost a system
    call and a wake-up of every listener per frame. MAVLink over UDP may carry
    several frames per datagram (every MAVLink parser reads a byte stream), and
    DATAGRAM_MAX keeps each within one Ethernet MTU for ground tools elsewhere.
    """
    out, current = [], b""
    for frame in frames:
        if current and len(current) + len(frame) > DATAGRAM_MAX:
            out.append(current)
            current = b""
        current += frame
    if current:
        out.append(current)
    return out


class LinkError(RuntimeError):
    """A socket of the vehicle could not be opened (one line: which, and why)."""


class GroundPort:
    """The vehicle's ground link: its socket, its peers, telemetry held to fill datagrams.

    Shared by this program and the in-process harness (mqharness/), so ground tools
    see the same link whichever transport carries the HIL messages."""

    def __init__(self, gcs: tuple[str, int], gcs_listen: tuple[str, int]):
        try:
            self.link = UdpLink(bind=gcs_listen, peer=None)
        except OSError as exc:
            raise LinkError(f"cannot listen on {gcs_listen[0]}:{gcs_listen[1]}: {exc.strerror or exc}") from None
        self.default = gcs
        self.peers: dict[tuple[str, int], float] = {}
        self.pending: list[bytes] = []
        self._pending_bytes = 0
        self.due = 0.0                 # wall time by which the pending frames go out

    def queue(self, frames: list[bytes], now: float, hold: bool = True) -> None:
        """Queue ``frames``; they wait (GCS_HOLD_S) only when ``hold``, and frames held
        before them go first, so the ground sees them in order."""
        if frames:
            if not self.pending:
                self.due = now + GCS_HOLD_S
            self.pending += frames
            self._pending_bytes += sum(map(len, frames))
            if not hold:
                self.send(now)
        self.send_when_due(now)

    def send_when_due(self, now: float) -> None:
        if self.pending and (self._pending_bytes >= GCS_FILL or now >= self.due):
            self.send(now)

    def send(self, now: float) -> None:
        peers = [self.default] + [p for p, seen in self.peers.items()
                                  if now - seen < PEER_TIMEOUT_S and p != self.default]
        for data in _datagrams(self.pending):
            for peer in peers:
                self.link.send_to(data, peer)
        self.pending, self._pending_bytes = [], 0

    def receive(self, vehicle: Vehicle, now: float) -> list[Outbox]:
        """The vehicle's answers to every datagram waiting from the ground (senders become peers)."""
        boxes = []
        for data, addr in self.link.recv_datagrams(0.0):
            self.peers[addr] = now
            boxes.append(vehicle.on_gcs_datagram(data, now))
        return boxes

    def close(self) -> None:
        self.link.close()


def say(lines) -> None:
    """The vehicle's one-line notices on standard output."""
    for line in lines:
        print(f"autopilot: {line}", flush=True)


class AutopilotApp:
    def __init__(self, settings: VehicleSettings, hil: tuple[str, int], gcs: tuple[str, int],
                 gcs_listen: tuple[str, int]):
        self.vehicle = Vehicle(settings)
        try:
            self.hil = UdpLink(bind=(hil[0], 0), peer=hil)
        except OSError as exc:
            raise LinkError(f"cannot open the HIL link to {hil[0]}:{hil[1]}: {exc.strerror or exc}") from None
        try:
            self.ground = GroundPort(gcs, gcs_listen)
        except LinkError:
            self.hil.close()
            raise
        self.gcs = self.ground.link
        self.stop_requested = False

    def _flush(self, box: Outbox, now: float, hold: bool = True) -> None:
        """Send ``box``: HIL frames at once, ground frames through the GroundPort."""
        for data in box.hil:
            self.hil.send_bytes(data)
        self.ground.queue(box.gcs, now, hold)
        if box.log:
            say(box.log)

    def run(self) -> int:
        vehicle, hil, gcs = self.vehicle, self.hil, self.gcs
        send_answer = hil.send_bytes
        say([f"{vehicle.settings.controller} controller, {vehicle.settings.estimator} estimator; "
             f"HIL to {hil.peer[0]}:{hil.peer[1]}, ground tools to {self.ground.default[0]}:"
             f"{self.ground.default[1]} and on {gcs.local_address[0]}:{gcs.local_address[1]}"])
        next_tick = 0.0
        socks = (hil, gcs)
        # Everything built at start-up (the dialect's classes, configs, the controller's
        # tables) is permanent: keep the cyclic collector from rescanning it every few steps.
        gc.freeze()
        while not self.stop_requested:
            # Lockstep: the next HIL_SENSOR comes within tens of us of our answer;
            # poll for it briefly before sleeping (UdpLink.spin_until_readable).
            spun = hil.spin_until_readable(SPIN_S)
            if not spun:
                timeout = _TICK_S
                if self.ground.pending:
                    timeout = min(timeout, max(0.0, self.ground.due - time.monotonic()))
                ready, _, _ = select.select(socks, (), (), timeout)
            now = time.monotonic()
            if spun or hil in ready:
                for data, _ in hil.recv_datagrams(0.0):
                    self._flush(vehicle.on_hil_datagram(data, now, send_answer), now)
            if spun:         # the ground link is polled after the answer, not before it
                ready = select.select((gcs,), (), (), 0.0)[0]
            if gcs in ready:
                for box in self.ground.receive(vehicle, now):
                    self._flush(box, now, hold=False)
            if now >= next_tick:
                next_tick = now + _TICK_S
                self._flush(vehicle.on_wall_tick(now), now, hold=False)
            self.ground.send_when_due(now)      # a hold may end with no new frames
        if self.ground.pending:
            self.ground.send(time.monotonic())
        say([f"stopped at sim time {vehicle.sim_time_s:.3f} s"])
        return 0

    def close(self) -> None:
        self.hil.close()
        self.ground.close()


def run(settings: VehicleSettings, hil, gcs, gcs_listen) -> int:
    try:
        app = AutopilotApp(settings, hil, gcs, gcs_listen)
    except LinkError as exc:
        print(f"mq-autopilot: {exc}", file=sys.stderr)
        return 1

    def stop(signum, frame):
        app.stop_requested = True

    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    try:
        return app.run()
    finally:
        app.close()
