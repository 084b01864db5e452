"""What the vehicle tells us, kept up to date and put into words (status, fly progress).

Owns: a Tracker fed every received message (a Connection listener), holding the
latest HEARTBEAT, position, attitude, rotor commands, reference, mission
progress, the sim's ground truth and its SIM_MOTn_LOSS values, and the text
rendering of a status snapshot and of a one-line flight progress.

Frames and units: positions local NED metres (shown as north/east/altitude up),
angles shown in degrees, rotor commands as W/W_max from SERVO_OUTPUT_RAW
(1000-2000 us), time = sim time from the messages' time_boot_ms.
Tracking error: |truth - reference| when the sim's HIL_STATE_QUATERNION and
HOME_POSITION are available, else |estimate (LOCAL_POSITION_NED) - reference|.

Must not: send anything or print (the CLI prints the strings).
"""
from __future__ import annotations

import math

from ground import modes
from ground.statustext import TextAssembler
from mqshared.geo import GeoOrigin
from mqshared.mavlink_ids import AUTOPILOT_COMPONENT, SIM_COMPONENT, SYSTEM_ID, mavlink
from mqshared.names import MOTOR_EFF_NAME, MOTOR_LOSS_PARAM
from mqshared.param_protocol import decode_param_id

_LOSS = MOTOR_LOSS_PARAM
_EFF = MOTOR_EFF_NAME
_LANDED = {
    mavlink.MAV_LANDED_STATE_ON_GROUND: "on ground", mavlink.MAV_LANDED_STATE_IN_AIR: "in air",
    mavlink.MAV_LANDED_STATE_TAKEOFF: "taking off", mavlink.MAV_LANDED_STATE_LANDING: "landing",
}


class Tracker:
    def __init__(self) -> None:
        self.msgs: dict[str, object] = {}          # latest per type from the vehicle
        self.truth = None                          # latest HIL_STATE_QUATERNION from the sim
        self.losses: dict[int, float] = {}
        self.eff: dict[int, float] = {}            # the vehicle's MOTn_EFF estimates (k = 1 - beta)
        self.reached: list[int] = []
        self.texts: list[str] = []
        self.sim_time_s: float | None = None
        self.accepted_at_s: dict[int, float | None] = {}   # command -> sim time of its ACCEPTED ack
        self._assembler = TextAssembler()

    def feed(self, msg) -> None:
        if msg.get_srcSystem() != SYSTEM_ID:
            return
        comp, kind = msg.get_srcComponent(), msg.get_type()
        if comp == SIM_COMPONENT:
            if kind == "HIL_STATE_QUATERNION":
                self.truth = msg
            elif kind == "PARAM_VALUE" and (m := _LOSS.match(decode_param_id(msg.param_id))):
                self.losses[int(m.group(1))] = float(msg.param_value)
            elif kind == "STATUSTEXT" and (text := self._assembler.feed(msg)) is not None:
                self.texts.append(text if text.startswith("sim") else "sim: " + text)
            return
        if comp != AUTOPILOT_COMPONENT:
            return
        self.msgs[kind] = msg
        if hasattr(msg, "time_boot_ms"):
            self.sim_time_s = msg.time_boot_ms * 1e-3
        if kind == "MISSION_ITEM_REACHED":
            self.reached.append(msg.seq)
        elif kind == "NAMED_VALUE_FLOAT" and (m := _EFF.match(decode_param_id(msg.name))):
            self.eff[int(m.group(1))] = float(msg.value)
        elif kind == "COMMAND_ACK" and msg.result == mavlink.MAV_RESULT_ACCEPTED:
            self.accepted_at_s[msg.command] = self.sim_time_s
        elif kind == "STATUSTEXT" and (text := self._assembler.feed(msg)) is not None:
            self.texts.append(text)

    # ---- derived values ---------------------------------------------------------------
    def mode(self) -> tuple[str, bool] | None:
        hb = self.msgs.get("HEARTBEAT")
        return None if hb is None else (modes.name(hb.base_mode, hb.custom_mode), modes.is_armed(hb.base_mode))

    def position_ned(self) -> tuple[tuple[float, float, float], str] | None:
        home = self.msgs.get("HOME_POSITION")
        if self.truth is not None and home is not None:
            origin = GeoOrigin(home.latitude * 1e-7, home.longitude * 1e-7, home.altitude * 1e-3)
            return origin.to_ned(self.truth.lat * 1e-7, self.truth.lon * 1e-7, self.truth.alt * 1e-3), "truth"
        local = self.msgs.get("LOCAL_POSITION_NED")
        return None if local is None else ((local.x, local.y, local.z), "estimate")

    def tracking_error(self) -> tuple[float, str] | None:
        target, pos = self.msgs.get("POSITION_TARGET_LOCAL_NED"), self.position_ned()
        if target is None or pos is None:
            return None
        return math.dist(pos[0], (target.x, target.y, target.z)), pos[1]

    def progress(self) -> tuple[int, int] | None:
        """(current seq, total) from MISSION_CURRENT."""
        cur = self.msgs.get("MISSION_CURRENT")
        return None if cur is None else (cur.seq, cur.total)

    def mission_complete(self) -> bool:
        cur = self.msgs.get("MISSION_CURRENT")
        return cur is not None and getattr(cur, "mission_state", 0) == mavlink.MISSION_STATE_COMPLETE

    def take_texts(self) -> list[str]:
        texts, self.texts = self.texts, []
        return texts

    # ---- rendering --------------------------------------------------------------------
    def progress_line(self) -> str:
        parts = []
        prog = self.progress()
        parts.append(f"item {prog[0] + 1} of {prog[1]}" if prog and prog[1] else "item -")
        parts.append(f"t={self.sim_time_s:7.2f} s" if self.sim_time_s is not None else "t=   -   ")
        mode = self.mode()
        parts.append(f"{mode[0]:<8}" if mode else "-")
        pos = self.position_ned()
        if pos:
            parts.append(f"N {pos[0][0]:6.2f} E {pos[0][1]:6.2f} alt {-pos[0][2]:5.2f} m")
        err = self.tracking_error()
        parts.append(f"err {err[0]:.3f} m ({err[1]})" if err else "err -")
        return "  ".join(parts)

    def status_lines(self) -> list[str]:
        mode = self.mode()
        ext = self.msgs.get("EXTENDED_SYS_STATE")
        landed = _LANDED.get(ext.landed_state, "landed state unknown") if ext else "landed state unknown"
        t = f"sim t={self.sim_time_s:.3f} s" if self.sim_time_s is not None else "sim time unknown"
        lines = [f"mode {mode[0]}  {'ARMED' if mode[1] else 'disarmed'}  {landed}  {t}" if mode
                 else "mode unknown (no HEARTBEAT yet)"]
        local = self.msgs.get("LOCAL_POSITION_NED")
        if local is not None:
            lines.append(f"position N {local.x:.3f} E {local.y:.3f} alt {-local.z:.3f} m   "
                         f"velocity N {local.vx:.2f} E {local.vy:.2f} D {local.vz:.2f} m/s (estimate)")
        att = self.msgs.get("ATTITUDE")
        if att is not None:
            lines.append(f"attitude roll {math.degrees(att.roll):.2f} pitch {math.degrees(att.pitch):.2f} "
                         f"yaw {math.degrees(att.yaw):.2f} deg")
        servo = self.msgs.get("SERVO_OUTPUT_RAW")
        if servo is not None:
            norm = [(getattr(servo, f"servo{i}_raw") - 1000) / 1000.0 for i in range(1, 7)]
            lines.append("rotors 1..6 W/W_max " + " ".join(f"{v:.3f}" for v in norm))
        err = self.tracking_error()
        if err is not None:
            lines.append(f"tracking error {err[0]:.3f} m ({err[1]} vs reference)")
        prog = self.progress()
        if prog is not None:
            # total UINT16_MAX (or 0 from older senders) means "no mission" (common.xml MISSION_CURRENT)
            has_mission = prog[1] not in (0, 0xFFFF)
            lines.append(f"mission item {prog[0] + 1} of {prog[1]}" if has_mission else "no mission loaded")
        lines.append("faults " + self.faults_text())
        if self.eff:
            # the vehicle's estimate beside the truth only the ground station may read
            est = " ".join(f"{self.eff.get(m, float('nan')):.2f}" for m in range(1, 7))
            true = " ".join(f"{1.0 - self.losses[m]:.2f}" if m in self.losses else "  - " for m in range(1, 7))
            lines.append(f"rotor effectiveness 1..6: estimated {est}   true (1 - SIM_MOTn_LOSS) {true}")
        return lines

    def faults_text(self) -> str:
        if len(self.losses) < 6:
            return "unknown (no SIM_MOTn_LOSS from the sim)"
        active = [f"motor {m} beta {b:.2f}" for m, b in sorted(self.losses.items()) if b > 0.0]
        return ", ".join(active) if active else "none (all SIM_MOTn_LOSS = 0)"
