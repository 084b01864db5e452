"""The vehicle's control step as a pure pipeline, returning one record per step.

Owns: the order of work in a control period - estimator -> fault estimator and
fault manager (autopilot/fault_manager.py) -> commander -> controller -> allocator
- and what flows between them (gain set, effectiveness, saturation feedback, the
rotor commands the fault estimator is told). When the fault manager says SPIN (issue 11)
the relaxed-hover cascade (autopilot/control/spin.py) and its allocation
(autopilot/allocation/spin.py) replace the controller and allocator for the rest of
the flight; the commander's plan goes on (yaw references ignored, one text says so). Sim time in integer microseconds,
rotor commands normalized W/W_max. The wiring (autopilot/vehicle.py) turns a
StepRecord into bytes (autopilot/link/step_telemetry.py).

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from typing import NamedTuple

from autopilot.allocation import Allocation, Allocator
from autopilot.allocation.spin import SpinAllocator
from autopilot.commander import Commander
from autopilot.commander_types import CommanderOutput, Severity
from autopilot.control.spin import SpinController
from autopilot.fault_manager import FaultManager, FaultStatus
from autopilot.topics import LandedState, SensorSample, StateEstimate, Wrench
from mqshared.relaxed_hover import spin_trim

IDLE_NORMALIZED = 0.1           # rotor command armed on the ground (spin, no lift), W/W_max
ZERO6 = (0.0,) * 6
_FDI_MIN_ALT_M = 0.5            # the estimator learns only this high above home (ground effect, contact)
_FDI_AIRBORNE = (LandedState.IN_AIR, LandedState.LANDING)


class StepRecord(NamedTuple):
    """What one control step decided (immutable; built every step, hence a NamedTuple)."""

    time_usec: int
    commander: CommanderOutput
    fault: FaultStatus
    wrench: Wrench | None             # the controller's output; None when not flying
    allocation: Allocation | None     # its allocation (unallocated, saturated); None when not flying
    motors: tuple[float, ...]         # the rotor commands to send, W/W_max


class ControlPipeline:
    """One control step at a time: step() -> StepRecord. ``gain_sets`` maps the fault
    manager's gain-set names to the controller's gains; ``ftc`` lets its decisions act."""

    def __init__(self, estimator, commander: Commander, fault_manager: FaultManager, controller,
                 allocator: Allocator, w_max_rad_s, gain_sets: dict, ftc: bool, spin=None):
        self.estimator, self.commander, self.fault_manager = estimator, commander, fault_manager
        self.controller, self.allocator = controller, allocator
        # The EKF's resets and detections (texts); other estimators have none.
        self._estimator_events = getattr(estimator, "events", None)
        self._origin_known = False
        self._w_max = tuple(w_max_rad_s)
        self._gain_sets, self._gain_set, self._ftc = gain_sets, "healthy", ftc
        # Saturation feedback (PX4 setSaturationStatus) with --ftc, to the controllers that adapt.
        self._set_saturation = getattr(controller, "set_saturation", None) if ftc else None
        self._set_rate_bounds = getattr(controller, "set_rate_bounds", None) if ftc else None
        self._rate_bounds = None        # the bounds last set (None: +-rate_max)
        self._lost = (False,) * 4       # the allocator's lost peripheral rotors last set
        self._flying, self._wrench = False, None
        self._spin_setup = spin         # (nominal airframe, SpinGains) or None: no relaxed hover
        self._spin = None               # (SpinController, SpinAllocator) once SPIN

    @property
    def spinning(self) -> bool:
        return self._spin is not None

    def sense(self, sample: SensorSample) -> tuple[str, ...]:
        """The estimator's step on each sensor sample; returns its texts (WARNING)."""
        est = self.estimator
        est.on_sensor(sample)
        texts = tuple(self._estimator_events()) if self._estimator_events is not None else ()
        if not self._origin_known and est.origin is not None:
            self._origin_known = True
            self.commander.set_origin(est.origin)
        return texts

    def step(self, time_usec: int, dt_s: float, sample: SensorSample, estimate: StateEstimate,
             now_wall_s: float) -> StepRecord:
        t_s = time_usec * 1e-6
        fault = self._fault_step(time_usec, sample, estimate)
        thrust = self._wrench.thrust_n if self._flying and self._wrench is not None else 0.0
        out = self.commander.update(t_s, estimate, thrust, now_wall_s)
        if self._ftc:           # the fault manager's gain set, with its manoeuvre guard
            self._use_gains(self.fault_manager.gains_for(time_usec, out.reference.v_W_m_s))
            if self._set_rate_bounds is not None:     # direction-dependent while recovered
                bounds = self.fault_manager.rate_bounds(self.controller.gains.rate_max)
                if bounds != self._rate_bounds:       # set_gains restores +-rate_max (None)
                    self._rate_bounds = bounds
                    self._set_rate_bounds(bounds)
        flying, alloc = out.armed and not out.idle, None
        if flying:
            controller, allocator = self._spin or (self.controller, self.allocator)
            if not self._flying:
                controller.reset() if self._spin is None else controller.reset(estimate.omega_B_rad_s[2])
            self._wrench = controller.update(t_s, dt_s, estimate, out.reference)
            alloc = allocator.allocate(self._wrench)
            motors = alloc.normalized
            if self._set_saturation is not None and self._spin is None:
                self._set_saturation(alloc.unallocated)
        else:
            self._wrench = None
            motors = (IDLE_NORMALIZED,) * 6 if out.armed else ZERO6
        self._flying = flying
        self.fault_manager.command(tuple([n * w for n, w in zip(motors, self._w_max)]))
        return StepRecord(time_usec, out, fault, self._wrench, alloc, motors)

    def _fault_step(self, time_usec: int, sample: SensorSample, estimate: StateEstimate) -> FaultStatus:
        """The FDI step on this period's IMU sample (before the commander, so its texts and a
        landing it asks for act in this step), and what the fault manager decided."""
        c = self.commander
        airborne = c.armed and c.landed_state in _FDI_AIRBORNE and -estimate.p_W_m[2] > _FDI_MIN_ALT_M
        fdi = self.fault_manager.step(time_usec, sample.gyro_B_rad_s, sample.accel_B_m_s2, airborne)
        for severity, text in fdi.texts:
            c.note(text, severity)
        if fdi.spin_k is not None and self._spin is None and self._spin_setup is not None:
            self._engage_spin(fdi.spin_k, estimate)
        if fdi.land:
            result = c.land()
            if not result.ok:
                c.note(f"FTC: landing refused: {result.reason}", Severity.CRITICAL)
        if self._ftc:
            self.allocator.set_effectiveness(fdi.effectiveness)
            lost = self.fault_manager.allocation_lost()
            if lost != self._lost:              # the lost-rotor clip while recovered
                self._lost = lost
                self.allocator.set_lost(lost)
        return fdi

    def _engage_spin(self, k, estimate: StateEstimate) -> None:
        """The relaxed hover from this step on, with the rotors ``k`` (0 = off)."""
        airframe, gains = self._spin_setup
        allocator = SpinAllocator(airframe, k, spin_trim(airframe, k, 0.0).axes[0])
        controller = SpinController(airframe, gains, k, allocator.torque_max_nm)
        controller.reset(estimate.omega_B_rad_s[2])
        self._spin = (controller, allocator)
        self.commander.note(f"Relaxed hover: spinning at {controller.spin_rate_cmd_rad_s:+g} rad/s on the "
                            f"{controller.axis} pair; yaw references ignored", Severity.CRITICAL)

    def adapt(self) -> None:
        """The flying controller's learning for the step just answered (AT2FBC's adaptive laws);
        run by the wiring after the answer is sent, while the sim steps."""
        (self._spin[0] if self._spin is not None else self.controller).adapt()

    def _use_gains(self, name: str) -> None:
        if name != self._gain_set:
            self._gain_set = name
            self.controller.set_gains(self._gain_sets[name])
            self._rate_bounds = None

    def stop(self) -> None:
        """The plant is gone: nothing flies until the commander says so again."""
        self._flying, self._wrench = False, None

    def reset(self) -> None:
        """A new plant (the sim restarted): the estimates start again, the gains healthy."""
        self.estimator.reset()
        self._origin_known = False
        self.fault_manager.reset()
        self._spin = None
        self._use_gains("healthy")
        self.allocator.set_effectiveness((1.0,) * 6)
        self._lost = (False,) * 4
        self.allocator.set_lost()
        self.stop()
