"""The HIL link in lockstep: the only sim code that touches sockets and the wall clock.

Owns: the loop of docs/architecture.md "The HIL link" (the frames of a period
and applying the answer are sim/link/period.py's, shared with mqharness/):
1. send nothing until an autopilot's HEARTBEAT arrives (autopilot field not
   MAV_AUTOPILOT_INVALID, so a ground tool or another sim cannot capture the
   link); its sender becomes the peer, and such a HEARTBEAT from another
   address later moves the peer (the autopilot restarted);
2. per period: HIL_SENSOR (+ HIL_GPS when due) + HIL_STATE_QUATERNION (+ the
   sim's HEARTBEAT, 1 Hz of sim time, MAV_AUTOPILOT_INVALID) in one datagram,
   stamped with sim time;
3. wait for the HIL_ACTUATOR_CONTROLS with that time_usec; a stale one is
   ignored and counted; meanwhile serve commands and parameters
   (sim/link/services.py) from the same socket; garbled data is counted and
   ignored;
4. apply the controls, run the period's physics steps, repeat.
The wait is bounded: after ``timeout_s`` of wall time with no answer it prints
one line, resends the same datagram (every ``timeout_s``), never advances sim
time, and prints one line when the autopilot answers again.

Pacing: ``speedup`` X > 0 paces to X times real time with a sleep debt
(ArduPilot SIM_Aircraft::sync_frame_time: debt += target - elapsed, floored at
-0.1 s, sleep when it exceeds 1 ms); 0 runs flat out. The achieved real-time
factor is in the summary. ``own_s`` records, per period, the wall time the sim
spent itself (everything except blocking in select for the answer and pacing
sleeps), and ``send_s`` the part of it inside sendto() (on loopback the kernel
delivers the datagram and wakes the peer in that call), for bench/sim_step.py.
"""
from __future__ import annotations

import gc
import select
import sys
import time
from dataclasses import dataclass

from mqshared.udp_link import UdpLink
from sim.link.codec import split_actuator_controls
from sim.link.period import SimPeriod, from_autopilot
from sim.simulation import Simulation

_POLL_S = 0.1                   # longest single select, so a stop request is seen quickly
_DEBT_FLOOR_S = -0.1
_MIN_SLEEP_S = 0.001
SPIN_S = 0.0005


class Pacer:
    """Real-time pacing with a sleep debt (the module docstring); the harness paces with it too."""

    def __init__(self, start_s: float):
        self._last_frame = start_s
        self._debt = 0.0

    def pace(self, target_s: float) -> None:
        """Sleep so that frames come ``target_s`` apart on average."""
        now = time.perf_counter()
        self._debt = max(_DEBT_FLOOR_S, self._debt + target_s - (now - self._last_frame))
        if self._debt > _MIN_SLEEP_S:
            time.sleep(self._debt)
            after = time.perf_counter()
            self._debt -= after - now
            now = after
        self._last_frame = now


@dataclass(frozen=True)
class RunSummary:
    time_s: float
    steps: int
    wall_s: float
    real_time_factor: float
    crashed: bool
    crash_reason: str
    resends: int
    stale_controls: int
    bad_packets: int
    bad_controls: int

    def line(self) -> str:
        crash = f"CRASHED ({self.crash_reason})" if self.crashed else "no crash"
        return (f"sim: done at t={self.time_s:.3f} s sim, {self.steps} steps, {self.wall_s:.2f} s wall, "
                f"real-time factor {self.real_time_factor:.2f}, {crash}; resends {self.resends}, "
                f"stale controls {self.stale_controls}, garbled packets {self.bad_packets}, "
                f"bad control values {self.bad_controls}")


class HilServer:
    def __init__(self, sim: Simulation, link: UdpLink, timeout_s: float = 1.0, speedup: float = 1.0,
                 duration_s: float | None = None, out=None, record_own_time: bool = False):
        self.sim = sim
        self.link = link
        self.timeout_s = timeout_s
        self.speedup = speedup
        # Busy-poll for the answer this long before sleeping in select (see
        # UdpLink.spin_until_readable): worth it only when running faster than
        # about 5x real time, where the wake-up latency is most of the period.
        self.spin_s = SPIN_S if speedup == 0.0 or speedup >= 5.0 else 0.0
        self.duration_usec = None if duration_s is None else round(duration_s * 1e6)
        self.out = out if out is not None else sys.stdout
        # The period's frames, packed with the link's ids and sequence counter (sim/link/period.py).
        self.period = SimPeriod(sim, link.mav)
        self.own_s: list[float] | None = [] if record_own_time else None
        self.send_s: list[float] | None = [] if record_own_time else None
        self.stop_requested = False
        self.resends = 0
        self.stale_controls = 0

    def request_stop(self) -> None:
        """Ask the loop to end after the current wait (safe from a signal handler)."""
        self.stop_requested = True

    def say(self, text: str) -> None:
        print(text, file=self.out, flush=True)

    def run(self) -> RunSummary:
        """Wait for the autopilot, then run lockstep until stopped or ``duration_s``."""
        wall0 = time.perf_counter()
        steps0 = self.sim.steps
        if self._wait_for_heartbeat():
            # Everything built so far (the dialect's classes, the configs) is permanent:
            # keep the cyclic collector from rescanning it thousands of times per second.
            gc.freeze()
            wall0 = time.perf_counter()
            self._pacer = Pacer(wall0)
            while not self.stop_requested and (self.duration_usec is None
                                               or self.sim.time_usec < self.duration_usec):
                self._period()
        wall = time.perf_counter() - wall0
        plant = self.sim.plant
        sim_s = (self.sim.steps - steps0) * self.sim.physics_dt_usec * 1e-6
        summary = RunSummary(self.sim.time_usec * 1e-6, self.sim.steps, wall, sim_s / wall if wall > 0 else 0.0,
                             plant.crashed, plant.crash_reason, self.resends, self.stale_controls,
                             self.link.bad_packets, self.sim.bad_controls)
        self.say(summary.line())
        return summary

    def _wait_for_heartbeat(self) -> bool:
        host, port = self.link.local_address
        self.say(f"sim: listening on {host}:{port}, waiting for an autopilot HEARTBEAT")
        while not self.stop_requested:
            for data, addr in self.link.recv_datagrams(_POLL_S):
                if any(from_autopilot(m) for m in self.link.parse(data)):
                    self._lock_peer(addr)
                    return True
        return False

    def _lock_peer(self, addr) -> None:
        self.link.peer = addr
        self.link.follow_sender = False
        self.say(f"sim: autopilot at {addr[0]}:{addr[1]}, lockstep from t={self.sim.time_usec * 1e-6:.3f} s")

    def _period(self) -> None:
        t_start = time.perf_counter()
        sim, link, period = self.sim, self.link, self.period
        for frame in period.pending():
            link.send_bytes(frame)
        t_usec, datagram = period.period_datagram()
        t_send = time.perf_counter()
        link.send_bytes(datagram)
        send_s = time.perf_counter() - t_send
        answer, waited = self._await_controls(t_usec, datagram)
        if answer is None:
            return
        period.apply(*answer)
        for _level, text in sim.notices:
            self.say(text)
        t_end = time.perf_counter()
        if self.own_s is not None:
            self.own_s.append(t_end - t_start - waited)
            self.send_s.append(send_s)
        if self.speedup > 0.0:
            self._pacer.pace(sim.period_usec * 1e-6 / self.speedup)

    def _await_controls(self, t_usec: int, datagram: bytes):
        """((controls, mode), seconds blocked) for the answer to ``t_usec``; (None, s) on stop."""
        link = self.link
        waited = 0.0
        stalled = False
        sent_at = time.perf_counter()
        deadline = sent_at + self.timeout_s
        while not self.stop_requested:
            t0 = time.perf_counter()
            remaining = deadline - t0
            if remaining <= 0.0:
                if not stalled:
                    stalled = True
                    peer = f"{link.peer[0]}:{link.peer[1]}" if link.peer else "nobody"
                    self.say(f"sim: waiting for HIL_ACTUATOR_CONTROLS for t={t_usec * 1e-6:.3f} s "
                             f"from {peer} (resending)")
                link.send_bytes(datagram)
                self.resends += 1
                deadline = t0 + self.timeout_s
                continue
            ready = (self.spin_s > 0.0 and link.spin_until_readable(min(self.spin_s, remaining))) or \
                select.select((link,), (), (), min(remaining, _POLL_S))[0]
            waited += time.perf_counter() - t0
            if not ready:
                continue
            answer = None
            for data, addr in link.recv_datagrams(0.0, max_count=1):
                found, rest = split_actuator_controls(data)
                for time_usec, _flags, controls, mode in found:
                    if time_usec == t_usec:
                        answer = (controls, mode)
                    else:
                        self.stale_controls += 1
                if rest:
                    self._serve(link.parse(rest), addr)
            if answer is not None:
                if stalled:
                    self.say(f"sim: HIL_ACTUATOR_CONTROLS resumed after {time.perf_counter() - sent_at:.1f} s "
                             f"wall; sim time held at t={t_usec * 1e-6:.3f} s")
                return answer, waited
        return None, waited

    def _serve(self, msgs, addr) -> None:
        if any(addr != self.link.peer and from_autopilot(m) for m in msgs):
            self._lock_peer(addr)
        for reply in self.period.serve(msgs):
            self.link.send_bytes(reply)
