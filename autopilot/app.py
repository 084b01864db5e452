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


class AutopilotApp:
    def __init__(self, settings: VehicleSettings, hil: tuple[str, int], gcs: tuple[str, int],
                 gcs_listen: tuple[str, int]):
        self.vehicle = Vehicle(settings)
        try:
            self.hil = UdpLink(bind=(hil[0], 0), peer=hil)
        except OSError as exc:
            raise LinkError(f"cannot open the HIL link to {hil[0]}:{hil[1]}: {exc.strerror or exc}") from None
        try:
            self.gcs = UdpLink(bind=gcs_listen, peer=None)
        except OSError as exc:
            self.hil.close()
            raise LinkError(f"cannot listen on {gcs_listen[0]}:{gcs_listen[1]}: {exc.strerror or exc}") from None
        self.gcs_default = gcs
        self.peers: dict[tuple[str, int], float] = {}
        self._gcs_pending: list[bytes] = []
        self._gcs_pending_bytes = 0
        self._gcs_due = 0.0            # wall time by which the pending frames go out
        self.stop_requested = False

    def _say(self, lines) -> None:
        for line in lines:
            print(f"autopilot: {line}", flush=True)

    def _flush(self, box: Outbox, now: float, hold: bool = True) -> None:
        """Send ``box``; its ground frames wait (GCS_HOLD_S) only when ``hold``, and
        frames held before them go first, so the ground sees them in order."""
        for data in box.hil:
            self.hil.send_bytes(data)
        if box.gcs:
            if not self._gcs_pending:
                self._gcs_due = now + GCS_HOLD_S
            self._gcs_pending += box.gcs
            self._gcs_pending_bytes += sum(map(len, box.gcs))
            if not hold:
                self._send_gcs(now)
        self._send_gcs_when_due(now)
        if box.log:
            self._say(box.log)

    def _send_gcs_when_due(self, now: float) -> None:
        if self._gcs_pending and (self._gcs_pending_bytes >= GCS_FILL or now >= self._gcs_due):
            self._send_gcs(now)

    def _send_gcs(self, now: float) -> None:
        peers = [self.gcs_default] + [p for p, seen in self.peers.items()
                                      if now - seen < PEER_TIMEOUT_S and p != self.gcs_default]
        for data in _datagrams(self._gcs_pending):
            for peer in peers:
                self.gcs.send_to(data, peer)
        self._gcs_pending, self._gcs_pending_bytes = [], 0

    def run(self) -> int:
        vehicle, hil, gcs = self.vehicle, self.hil, self.gcs
        send_answer = hil.send_bytes
        self._say([f"{vehicle.settings.controller} controller, {vehicle.settings.estimator} estimator; "
                   f"HIL to {hil.peer[0]}:{hil.peer[1]}, ground tools to {self.gcs_default[0]}:"
                   f"{self.gcs_default[1]} and on {gcs.local_address[0]}:{gcs.local_address[1]}"])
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
                if self._gcs_pending:
                    timeout = min(timeout, max(0.0, self._gcs_due - time.monotonic()))
                ready, _, _ = select.select(socks, (), (), timeout)
            now = time.monotonic()
            if spun or hil in ready:
                for data, _ in hil.recv_datagrams(0.0):
                    self._flush(vehicle.on_hil_datagram(data, now, send_answer), now)
            if spun:         # the ground link is polled after the answer, not before it
                ready = select.select((gcs,), (), (), 0.0)[0]
            if gcs in ready:
                for data, addr in gcs.recv_datagrams(0.0):
                    self.peers[addr] = now
                    self._flush(vehicle.on_gcs_datagram(data, now), now, hold=False)
            if now >= next_tick:
                next_tick = now + _TICK_S
                self._flush(vehicle.on_wall_tick(now), now, hold=False)
            self._send_gcs_when_due(now)      # a hold may end with no new frames
        if self._gcs_pending:
            self._send_gcs(time.monotonic())
        self._say([f"stopped at sim time {vehicle.sim_time_s:.3f} s"])
        return 0

    def close(self) -> None:
        self.hil.close()
        self.gcs.close()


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
