"""Benchmark: the sim's own wall time per 4 ms HIL period against a trivial responder.

Runs the real lockstep loop (sim/link/hil.py, default configs, noise on, rigid
model, speedup 0) over loopback UDP against a responder in a second process
that answers each HIL_SENSOR at once with a fixed HIL_ACTUATOR_CONTROLS (same
time_usec), waiting for it as the autopilot does (busy-poll, then select). The sim's share of a period is everything except the time blocked
in select() waiting for that answer: 4 RK4 physics steps, sensors, encoding,
send, receive and decode; the part spent inside sendto() (where the kernel
delivers the datagram and wakes the responder) is shown separately. On a
shared 2-vCPU VM these wall-clock figures move a lot with other load, so the
bench also times the same work with no sockets in one process (best of 7
repeats), which is stable. Not a test. Last line: ``sim_step_us=<median>``
(the lockstep median, sendto included).

    python bench/sim_step.py [--periods N] [--model rigid|paper] [--profile]
"""
from __future__ import annotations

import argparse
import cProfile
import io
import multiprocessing
import os
import pstats
import struct
import time
import timeit

import numpy as np

from mqshared.airframe import load_airframe
from mqshared.mavlink_ids import SIM_COMPONENT, SYSTEM_ID, mavlink
from mqshared.udp_link import UdpLink
from sim.app import DEFAULT_AIRFRAME, DEFAULT_CONFIG, build_simulation
from sim.config import load_sim_config
from sim.link.codec import split_actuator_controls
from sim.link.hil import HilServer
from sim.link.period import SimPeriod
from sim.physics import hover_speeds

_SENSOR_ID = mavlink.MAVLINK_MSG_ID_HIL_SENSOR


def responder(sim_address, controls) -> None:
    """Heartbeat until the sim streams, then answer every HIL_SENSOR; stop after 2 s of silence."""
    link = UdpLink(peer=sim_address, system_id=SYSTEM_ID, component_id=mavlink.MAV_COMP_ID_AUTOPILOT1)
    hb = mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_HEXAROTOR, mavlink.MAV_AUTOPILOT_GENERIC,
                                           mavlink.MAV_MODE_FLAG_SAFETY_ARMED, 0, mavlink.MAV_STATE_ACTIVE, 3)
    mode, flags = mavlink.MAV_MODE_FLAG_SAFETY_ARMED, mavlink.HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP
    started = False
    quiet_since = time.monotonic()
    while time.monotonic() - quiet_since < 2.0:
        # waits the way the real autopilot does (autopilot/app.py): a short busy-poll first
        datagrams = link.recv_datagrams(0.2, spin_s=0.0005)
        if not started:
            link.send(hb)
        for data, _ in datagrams:
            quiet_since = time.monotonic()
            # our sim puts HIL_SENSOR first in its datagram: msgid at bytes 7..9, time_usec at 10
            if len(data) > 18 and data[7] | data[8] << 8 | data[9] << 16 == _SENSOR_ID:
                started = True
                t_usec = struct.unpack_from("<Q", data, 10)[0]
                link.send(mavlink.MAVLink_hil_actuator_controls_message(t_usec, controls, mode, flags))
    link.close()


def compute_only_us(model: str, periods: int = 2000) -> float:
    """Best-of-7 time per period of sense + encode + decode + 4 physics steps, without sockets."""
    config = load_sim_config(DEFAULT_CONFIG)
    airframe = load_airframe(DEFAULT_AIRFRAME)
    sim = build_simulation(config, airframe, model, init_pos_ned_m=(0.0, 0.0, -5.0))
    w = hover_speeds(airframe)
    sim.plant.reset(p_W_m=(0.0, 0.0, -5.0), rotor_speed_rad_s=w)
    period_io = SimPeriod(sim, mavlink.MAVLink(None, SYSTEM_ID, SIM_COMPONENT))   # as sim/link/hil.py's
    controls = [x / m for x, m in zip(w, airframe.rotors.speed_max_rad_s)] + [0.0] * 10
    ap = mavlink.MAVLink(None, SYSTEM_ID, mavlink.MAV_COMP_ID_AUTOPILOT1)
    answers = {k * config.hil_period_usec: mavlink.MAVLink_hil_actuator_controls_message(
        k * config.hil_period_usec, controls, mavlink.MAV_MODE_FLAG_SAFETY_ARMED, 1).pack(ap)
        for k in range(7 * periods + 1)}

    def period():
        t_usec, _datagram = period_io.period_datagram()
        found, _ = split_actuator_controls(answers[t_usec])
        period_io.apply(found[0][2], found[0][3])

    return min(timeit.repeat(period, number=periods, repeat=7)) / periods * 1e6


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--periods", type=int, default=5000)
    p.add_argument("--model", default="rigid", choices=("rigid", "paper"))
    p.add_argument("--profile", action="store_true", help="print the top of a cProfile of the sim loop")
    args = p.parse_args()
    load_before = os.getloadavg()[0]
    config = load_sim_config(DEFAULT_CONFIG)
    airframe = load_airframe(DEFAULT_AIRFRAME)
    # hover speeds from 5 m up: the vehicle stays airborne for the whole run
    sim = build_simulation(config, airframe, args.model, init_pos_ned_m=(0.0, 0.0, -5.0))
    w = hover_speeds(airframe)
    controls = [x / m for x, m in zip(w, airframe.rotors.speed_max_rad_s)] + [0.0] * 10
    link = UdpLink(system_id=SYSTEM_ID, component_id=SIM_COMPONENT)
    proc = multiprocessing.get_context("spawn").Process(target=responder, args=(link.local_address, controls))
    proc.start()
    server = HilServer(sim, link, timeout_s=1.0, speedup=0.0,
                       duration_s=args.periods * config.hil_period_usec * 1e-6,
                       out=io.StringIO(), record_own_time=True)
    profiler = cProfile.Profile() if args.profile else None
    if profiler:
        profiler.enable()
    summary = server.run()
    if profiler:
        profiler.disable()
    proc.join(timeout=10)
    link.close()
    own_us = np.array(server.own_s[50:]) * 1e6          # skip warm-up periods
    send_us = np.array(server.send_s[50:]) * 1e6
    compute_us = own_us - send_us
    print(f"load average before the run: {load_before:.2f} (other processes share these cores)")
    print(f"periods {len(server.own_s)} ({summary.time_s:.1f} s sim, {summary.wall_s:.2f} s wall, "
          f"real-time factor {summary.real_time_factor:.1f}, model {args.model}, noise on)")
    print(f"sim share per 4 ms period (us): median {np.median(own_us):.1f}, mean {own_us.mean():.1f}, "
          f"p90 {np.percentile(own_us, 90):.1f}, p99 {np.percentile(own_us, 99):.1f}, min {own_us.min():.1f}")
    print(f"  of which inside sendto() (kernel loopback delivery + waking the responder): median "
          f"{np.median(send_us):.1f}; the rest (physics, sensors, encode, recv, decode): median "
          f"{np.median(compute_us):.1f}, p90 {np.percentile(compute_us, 90):.1f}")
    print(f"wall per period incl. responder (us): {summary.wall_s / len(server.own_s) * 1e6:.1f}; "
          f"resends {summary.resends}, stale {summary.stale_controls}, crashed {summary.crashed}")
    print(f"same work without sockets, one process, best of 7 x 2000 periods: "
          f"{compute_only_us(args.model):.1f} us per period")
    if profiler:
        out = io.StringIO()
        pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(18)
        print(out.getvalue())
    print(f"sim_step_us={np.median(own_us):.1f}")


if __name__ == "__main__":
    main()
