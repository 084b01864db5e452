"""The vehicle: COMPOSITION ROOT of the autopilot (start reading here).

Owns: wiring the estimator, commander/navigator, controller, allocator, the
parameter store and the MAVLink services together, and the order of work in
one control step. No sockets and no clocks: the program's I/O loop
(autopilot/app.py) hands datagrams in with the wall time, and sends the bytes
that come back on the link they are meant for (``Outbox.hil`` to the sim,
``Outbox.gcs`` to the ground).

One HIL datagram from the sim (lockstep, DESIGN 3) carries HIL_SENSOR, maybe
HIL_GPS, HIL_STATE_QUATERNION and the sim's messages. Per datagram:
  1. GPS and ground truth go to the estimator (and truth, decimated, to the ground);
  2. HIL_SENSOR sets the vehicle's clock (sim time) and runs the pure pipeline
     (autopilot/pipeline.py): estimator -> fault estimator/manager -> commander
     -> controller -> allocator, one StepRecord; its rotor commands go out as
     HIL_ACTUATOR_CONTROLS with the sensor's time_usec, sent first;
  3. then the record's events and streams (autopilot/link/step_telemetry.py),
     telemetry due at this sim time, and routed messages.
A resent HIL_SENSOR (same time_usec: the sim timed out waiting) is answered with
the same command without a second step; sim time going back (the sim restarted)
resets the estimator and ends any flight, as a lost plant does. The controller
runs at ``rate_hz`` on sim time; sensor messages in between are answered with
the last command.

Wall time (on_wall_tick): no HIL_SENSOR for 1 s -> the plant is lost (disarm,
STATUSTEXT, SYS_STATUS unhealthy). HEARTBEAT and SYS_STATUS also go out on wall
time whenever sim time has not produced one for 1.5 s (sim stopped, or running
slower than real time), because ground tools drop a vehicle after about 3 s of
silence (MAVSDK DEFAULT_HEARTBEAT_TIMEOUT_S = 3).

The controller never learns an injected fault except through what it measures:
its inputs are the estimate and the reference; the sim's fault commands,
parameters and texts are routed past it (autopilot/link/router.py).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from autopilot.allocation import Allocator
from autopilot.commander import Commander, EventKind
from autopilot.commander_types import Severity
from autopilot.control import make_controller
from autopilot.estimation import make_estimator
from autopilot.fault_manager import FaultManager
from autopilot.flight_commands import register_flight_commands
from autopilot.link import telemetry
from autopilot.link.hil import (GPS_ID, SENSOR_ID, TRUTH_ID, ActuatorEncoder, gps_sample,
                                ground_truth, sensor_sample, split_hil)
from autopilot.link.missions import MissionServer, item_reached_message
from autopilot.link.router import Router
from autopilot.link.services import GcsServices
from autopilot.link.snapshot import VehicleSnapshot
from autopilot.link.step_telemetry import MISSION_STATE, SEVERITY, allocation_frames, control_frames
from autopilot.pipeline import ZERO6, ControlPipeline, StepRecord
from autopilot.settings import VehicleSettings
from autopilot.link.fdi_telemetry import effectiveness_frames
from autopilot.topics import FlightMode, MotorCommand
from autopilot.tuning import vehicle_params
from mqshared.hil_codec import Framer
from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SYSTEM_ID, mavlink
from mqshared.udp_link import parse_datagram

_HIL_TIMEOUT_S = 1.0            # wall time without HIL_SENSOR -> the plant is lost
_SIM_HEARTBEAT_S = 1.0          # wall-time HEARTBEAT period to the sim (it starts on one)
_SIM_CALL_S = 0.05              # ... while no sensor data comes (the sim may be starting)
_GCS_STATUS_FLOOR_S = 1.5       # longest wall-time gap between HEARTBEATs to the ground
_U_INTERVAL_US = 20_000         # NAMED_VALUE_FLOAT U1..U4 (Fig. 9) at 50 Hz sim time
_EFF_INTERVAL_US = 100_000      # MOT1_EFF..MOT6_EFF, the allocation's streams at 10 Hz sim time


@dataclass
class Outbox:
    """Bytes to send after one input: to the sim (HIL link) and to the ground."""

    hil: list[bytes] = field(default_factory=list)
    gcs: list[bytes] = field(default_factory=list)
    log: list[str] = field(default_factory=list)      # one-line notices for the terminal


class Vehicle:
    def __init__(self, settings: VehicleSettings):
        self.settings = s = settings
        self.airframe = s.airframe
        self.controller = make_controller(s.controller, s.airframe, s.gains)
        self.allocator = Allocator(s.airframe)
        self.estimator = make_estimator(s.estimator, s.estimator_config)
        self._uses_truth = s.estimator == "truth"     # the EKF ignores ground truth: skip decoding it
        # The EKF's health (ESTIMATOR_STATUS); other estimators have none.
        self._estimator_health = getattr(self.estimator, "health", None)
        self.commander = Commander(s.flight, None, s.airframe.mass_kg * s.airframe.gravity_m_s2)
        # Active FTC (issue 10): the fault manager picks the gain set and the allocation's
        # effectiveness; without --ftc it only estimates and reports.
        self.fault_manager = FaultManager(s.airframe, 1.0 / s.rate_hz, active=s.ftc)
        if s.ftc and s.healthy_gains is not None:
            self.controller.set_gains(s.healthy_gains)
        gain_sets = {"fault": s.gains, "healthy": s.healthy_gains or s.gains, "severe": s.severe_gains or s.gains,
                     "recovered": s.recovered_gains or s.gains}
        self.pipeline = ControlPipeline(
            self.estimator, self.commander, self.fault_manager, self.controller, self.allocator,
            s.airframe.rotors.speed_max_rad_s, gain_sets, s.ftc,
            spin=(s.airframe, s.spin_gains) if s.spin_gains is not None else None)
        self._next_eff_us = 0
        self.params = vehicle_params(self.controller, self.commander, self.estimator)
        missions = MissionServer(SYSTEM_ID, AUTOPILOT_COMPONENT, validator=self._validate_mission,
                                 on_change=self._mission_changed, on_set_current=self._set_current)
        self.services = GcsServices(self.params, missions=missions)
        register_flight_commands(self.services.commands, self.commander)
        self.router = Router()
        self._hil_mav = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
        self._gcs_mav = mavlink.MAVLink(None, SYSTEM_ID, AUTOPILOT_COMPONENT)
        for mav in (self._hil_mav, self._gcs_mav):
            mav.robust_parsing = True       # garbage becomes BAD_DATA, never an exception
        self._actuators = ActuatorEncoder(self._hil_mav)
        # msg -> bytes with this link's ids and the next sequence number. Each link numbers
        # its own frames (MAVLink's per-link sequence, used by ground tools to count loss):
        # pack through these, never msg.pack(mav) directly. Framer.pack gives pymavlink's
        # bytes at less than half its cost (telemetry is several messages per step).
        self._gcs_framer = Framer(self._gcs_mav)
        self._gcs = self._gcs_framer.pack
        self._hil = Framer(self._hil_mav).pack
        rotors = s.airframe.rotors
        self._thrust_max_n = sum(k * w * w for k, w in zip(rotors.thrust_coeff_n_s2, rotors.speed_max_rad_s))
        self._control_period_us = round(1e6 / s.rate_hz)
        self._next_control_us = 0
        self._last_control_us: int | None = None
        self._last_sensor_us: int | None = None
        self._last_answer = b""
        self._last_hil_wall: float | None = None
        self._last_heartbeat_wall = -1e9
        self._last_gcs_heartbeat_wall = -1e9
        self._gps = None
        self._hil_connected = False
        self._record: StepRecord | None = None       # the last control step's
        self._motors = ZERO6                         # the rotor commands sent
        self._estimate = None
        self._next_u_us = 0
        self._autostart_pending = s.autostart_at_s is not None
        self._autostart_refused = False

    @property
    def last_step(self) -> StepRecord | None:
        """The last control step's record (None before the first, and after a sim restart)."""
        return self._record

    @property
    def sim_time_s(self) -> float:
        return (self._last_sensor_us or 0) * 1e-6

    # -- the HIL link --------------------------------------------------------
    def on_hil_datagram(self, data: bytes, now_wall_s: float, send_answer=None) -> Outbox:
        """Everything one datagram from the sim asks for. ``send_answer(bytes)``, when
        given, gets the HIL_ACTUATOR_CONTROLS answer the moment it exists, so the sim
        (waiting in lockstep) is not held up by the telemetry work that follows."""
        box = Outbox()
        found, rest = split_hil(data)
        sensor = None
        for msg_id, fields_, frame in found:
            if msg_id == SENSOR_ID:
                sensor = fields_
            elif msg_id == GPS_ID:
                self._gps = gps_sample(fields_)
                self.estimator.on_gps(self._gps)
            elif msg_id == TRUTH_ID:
                if self._uses_truth:
                    self.estimator.on_truth(ground_truth(fields_))
                if self.router.truth_due(fields_[0]):
                    box.gcs.append(frame)
        if rest:
            for msg in parse_datagram(self._hil_mav, rest)[0]:
                self._route_from_hil(msg, box)
        if sensor is not None:
            self._last_hil_wall = now_wall_s
            if not self._hil_connected:
                self._set_hil(True, box)
            self._on_sensor(sensor, now_wall_s, box, send_answer or box.hil.append)
        return box

    def _route_from_hil(self, msg, box: Outbox) -> None:
        route = self.router.from_hil(msg)
        if route.to_gcs:
            box.gcs.append(msg.get_msgbuf())
        box.gcs.extend(self._gcs(m) for m in route.send_gcs)

    def _on_sensor(self, f: tuple, now_wall_s: float, box: Outbox, answer) -> None:
        time_usec = f[0]
        if time_usec == self._last_sensor_us:          # a resend: same answer, no new step
            answer(self._last_answer)
            return
        if self._last_sensor_us is not None and time_usec < self._last_sensor_us:
            self._sim_restarted(time_usec, box)
        self._last_sensor_us = time_usec
        sample = sensor_sample(f)
        for text in self.pipeline.sense(sample):
            for m in self.services.text(text, mavlink.MAV_SEVERITY_WARNING):
                box.gcs.append(self._gcs(m))
            box.log.append(text)
        estimate = self.estimator.estimate()
        stepped = estimate is not None and time_usec >= self._next_control_us
        if stepped:
            # On a grid of sim time, so the rate holds whatever the sensor period; the
            # controller integrates over the time that really passed since its last step.
            period = self._control_period_us
            self._next_control_us += ((time_usec - self._next_control_us) // period + 1) * period
            last, self._last_control_us = self._last_control_us, time_usec
            self._estimate = estimate
            self._autostart(time_usec * 1e-6)
            dt_s = (time_usec - last) * 1e-6 if last is not None else period * 1e-6
            self._record = self.pipeline.step(time_usec, dt_s, sample, estimate, now_wall_s)
            self._motors = self._record.motors
        armed = self._record is not None and self._record.commander.armed
        self._last_answer = self._actuators.encode(MotorCommand(time_usec, self._motors, armed))
        answer(self._last_answer)
        # The sim steps on that answer; the controller's learning for the next step
        # (AT2FBC's adaptive laws) runs meanwhile instead of before it.
        self.pipeline.adapt()
        if self._record is not None:
            self._after_step(time_usec, box, now_wall_s, stepped)

    def _autostart(self, t_s: float) -> None:
        """Scenario runs: arm and start the stored mission at an exact sim time."""
        if not self._autostart_pending or t_s < self.settings.autostart_at_s:
            return
        c = self.commander
        result = c.set_mode(FlightMode.MISSION)
        if result.ok:
            result = c.arm()
        if result.ok:
            self._autostart_pending = False
            c.note(f"Autostart: mission started at t = {t_s:.3f} s")
        elif not self._autostart_refused:
            self._autostart_refused = True
            c.note(f"Autostart waiting: {result.reason}")

    def _sim_restarted(self, time_usec: int, box: Outbox) -> None:
        """Sim time went back: a new plant. The estimate and any flight belong to the old one."""
        line = (f"sim time went back from {self._last_sensor_us * 1e-6:.3f} s to {time_usec * 1e-6:.3f} s: "
                "the sim restarted; estimator reset")
        box.log.append(line)
        c = self.commander
        if c.armed:                                  # the flight is over, as when the plant is lost
            c.set_hil_connected(False)
            c.set_hil_connected(True)
        c.note("Sim restarted: estimator reset")
        self.pipeline.reset()
        self._next_eff_us = 0
        self._record, self._estimate, self._motors = None, None, ZERO6
        self._next_control_us = self._next_u_us = 0
        self._last_control_us = None
        self.services.telemetry.scheduler.next_due_us = 0    # streams restart on the new clock

    def _after_step(self, time_usec: int, box: Outbox, now_wall_s: float, stepped: bool) -> None:
        """The record's events (once: only on the sample that made it) and the due streams."""
        rec = self._record
        out, services = rec.commander, self.services
        for ev in (out.events if stepped else ()):
            if ev.kind is EventKind.ITEM_REACHED and ev.seq is not None:
                box.gcs.append(self._gcs(item_reached_message(ev.seq)))
            if ev.kind is not EventKind.MISSION_CURRENT or ev.severity is not Severity.DEBUG:
                box.gcs.extend(self._gcs(m) for m in services.text(ev.text, SEVERITY[ev.severity]))
                box.log.append(ev.text)
        services.missions.current_seq = out.mission_current
        services.missions.mission_state = MISSION_STATE[out.mission_state]
        if time_usec >= services.telemetry.scheduler.next_due_us:
            for m in services.tick(self._snapshot(time_usec)):
                if m.get_msgId() == mavlink.MAVLINK_MSG_ID_HEARTBEAT:
                    self._last_gcs_heartbeat_wall = now_wall_s
                box.gcs.append(self._gcs(m))
        self._streams(rec, time_usec, box)

    def _streams(self, rec: StepRecord, time_usec: int, box: Outbox) -> None:
        """The record's NAMED_VALUE streams: MOTn_EFF and the allocation's at 10 Hz, U1..U4 at 50 Hz."""
        ms = time_usec // 1000
        if time_usec >= self._next_eff_us:
            self._next_eff_us = time_usec + _EFF_INTERVAL_US
            box.gcs += effectiveness_frames(self._gcs_framer, ms, rec.fault.estimate.k)
            if rec.allocation is not None:
                box.gcs += allocation_frames(self._gcs_framer, ms, rec.allocation)
        if rec.wrench is not None and time_usec >= self._next_u_us:
            self._next_u_us = time_usec + _U_INTERVAL_US
            box.gcs += control_frames(self._gcs_framer, ms, rec.wrench)

    def _reported_mode(self, mode: FlightMode) -> FlightMode:
        """SPIN while the relaxed hover flies a hold or the mission (LAND and RTL show as themselves)."""
        if self.pipeline.spinning and mode in (FlightMode.HOLD, FlightMode.TAKEOFF, FlightMode.MISSION):
            return FlightMode.SPIN
        return mode

    def _snapshot(self, time_usec: int) -> VehicleSnapshot:
        rec, est = self._record, self._estimate
        out, ref, wrench = rec.commander, rec.commander.reference, rec.wrench
        origin = self.estimator.origin
        return VehicleSnapshot(
            time_usec=time_usec, mode=self._reported_mode(out.mode), armed=out.armed,
            landed_state=out.landed_state, hil_connected=self._hil_connected,
            gps_fix=origin is not None, estimator_ok=bool(est is not None and est.valid), gps=self._gps,
            estimator_health=self._estimator_health,
            prearm_ok=bool(self._hil_connected and est is not None and est.valid),
            p_W_m=est.p_W_m, v_W_m_s=est.v_W_m_s, euler_rad=est.euler_rad, omega_B_rad_s=est.omega_B_rad_s,
            origin=origin, home_p_W_m=(0.0, 0.0, 0.0) if origin is not None else None,
            reference=ref if out.armed else None,
            att_ref_euler_rad=self._attitude_reference(ref.yaw_rad) if out.armed else None,
            thrust_ref_norm=(wrench.thrust_n / self._thrust_max_n) if wrench is not None else None,
            motors_normalized=self._motors, mission_seq=out.mission_current,
            mission_total=out.mission_total,
            mission_state=self.services.missions.mission_state,      # as _after_step set it
            motors_ok=rec.fault.motors_ok)

    def _attitude_reference(self, yaw_rad: float) -> tuple[float, float, float]:
        """The controller's roll/pitch setpoint where it has one (the cascaded baselines report
        phi_d/theta_d); AT2FBC's is zero by design (Eq. 27: phi* = theta* = 0). Runs with
        every snapshot, so diagnostics() (AT2FBC's costs ~10 us) is only asked where it has one."""
        if self._record.wrench is None or not self.controller.tilt_setpoint:
            return 0.0, 0.0, yaw_rad
        d = self.controller.diagnostics()
        return d.get("phi_d", 0.0), d.get("theta_d", 0.0), yaw_rad

    def _set_hil(self, connected: bool, box: Outbox) -> None:
        self._hil_connected = connected
        self.commander.set_hil_connected(connected)
        line = "HIL link up: sensor data from the sim" if connected else \
            f"HIL link lost: no HIL_SENSOR for {_HIL_TIMEOUT_S:.0f} s (vehicle unhealthy)"
        box.log.append(line)

    # -- the ground link ----------------------------------------------------
    def on_gcs_datagram(self, data: bytes, now_wall_s: float) -> Outbox:
        box = Outbox()
        for msg in parse_datagram(self._gcs_mav, data)[0]:
            self.commander.gcs_message(now_wall_s)
            route = self.router.from_gcs(msg)
            if route.to_hil:
                box.hil.append(msg.get_msgbuf())
            box.hil.extend(self._hil(m) for m in route.send_hil)
            box.gcs.extend(self._gcs(m) for m in route.send_gcs)
            if route.to_vehicle:
                box.gcs.extend(self._gcs(m) for m in self.services.handle(msg, now_wall_s))
        return box

    # -- wall-time housekeeping (call every loop) -----------------------------
    def on_wall_tick(self, now_wall_s: float) -> Outbox:
        box = Outbox()
        box.gcs.extend(self._gcs(m) for m in self.services.poll(now_wall_s))
        if self._hil_connected and now_wall_s - self._last_hil_wall > _HIL_TIMEOUT_S:
            self._lose_hil(now_wall_s, box)
        # Until the sim streams, call it often: a sim that just started waits for this
        # HEARTBEAT before its first step, so a 1 s period would idle it up to 1 s.
        period = _SIM_HEARTBEAT_S if self._hil_connected else _SIM_CALL_S
        if now_wall_s - self._last_heartbeat_wall >= period:
            self._last_heartbeat_wall = now_wall_s
            # To the sim: it starts streaming on an autopilot HEARTBEAT and keeps its peer.
            box.hil.append(self._hil(telemetry.heartbeat(self._status_snapshot())))
        if now_wall_s - self._last_gcs_heartbeat_wall >= _GCS_STATUS_FLOOR_S:
            self._last_gcs_heartbeat_wall = now_wall_s
            snap = self._status_snapshot()
            box.gcs += [self._gcs(telemetry.heartbeat(snap)), self._gcs(telemetry.sys_status(snap))]
        return box

    def _lose_hil(self, now_wall_s: float, box: Outbox) -> None:
        """No HIL_SENSOR for _HIL_TIMEOUT_S of wall time: the plant is gone (DESIGN 4 failsafe)."""
        self._set_hil(False, box)
        self._motors = ZERO6
        self.pipeline.stop()
        if self._estimate is None:         # the commander has not run yet: tell the ground ourselves
            texts = [(box.log[-1], mavlink.MAV_SEVERITY_WARNING)]
        else:                               # its events say whether a flight was lost
            out = self.commander.update(self._last_sensor_us * 1e-6, self._estimate, 0.0, now_wall_s)
            self._record = self._record._replace(commander=out, wrench=None, allocation=None, motors=ZERO6)
            texts = [(ev.text, SEVERITY[ev.severity]) for ev in out.events]
            box.log.extend(text for text, _ in texts)
        for text, severity in texts:
            box.gcs.extend(self._gcs(m) for m in self.services.text(text, severity))
        box.gcs.append(self._gcs(telemetry.sys_status(self._status_snapshot())))

    def _status_snapshot(self) -> VehicleSnapshot:
        """What HEARTBEAT and SYS_STATUS say right now, between control steps too."""
        c, hil = self.commander, self._hil_connected
        ok = hil and self.estimator.ready
        return VehicleSnapshot(time_usec=self._last_sensor_us or 0, mode=self._reported_mode(c.mode), armed=c.armed,
                               landed_state=c.landed_state, hil_connected=hil,
                               gps_fix=hil and self.estimator.origin is not None, estimator_ok=ok,
                               prearm_ok=ok, motors_ok=self._record is None or self._record.fault.motors_ok)

    # -- missions -------------------------------------------------------------
    def _validate_mission(self, items):
        result = self.commander.check_mission(items)
        if result.ok:
            return None
        code = getattr(mavlink, "MAV_MISSION_" + result.code, mavlink.MAV_MISSION_ERROR) \
            if result.code else mavlink.MAV_MISSION_ERROR
        return code, result.reason

    def _mission_changed(self, items) -> None:
        self.commander.set_mission(items)

    def _set_current(self, seq: int, reset: bool) -> str | None:
        result = self.commander.set_mission_current(seq)
        return None if result.ok else result.reason
