"""Active FTC through the vehicle (autopilot/vehicle.py + fault_manager.py), sim and vehicle in one
process exchanging the HIL datagrams (mqharness/lockstep.py): what a user sees over MAVLink."""
import pytest

from autopilot.settings import load_gains
from autopilot.topics import FlightMode
from ground.statustext import TextAssembler
from mqshared.mavlink_ids import mavlink
from mqshared.resources import config_path
from sim.faults import FaultEvent, FaultSchedule

from mission_wire import mission_pair

START_S = 3.0


def fly(faults, t_end_s, ftc=True):
    """(vehicle, [(t_s, msg)] sent to the ground, gain sets seen) of a Task 1 flight on truth, no noise."""
    schedule = FaultSchedule(tuple(FaultEvent(START_S + t, m, b) for t, m, b in faults))
    sim, vehicle, pair, parser = mission_pair(schedule, "task1_rectangle.yaml", "truth", False, START_S, ftc)
    sent, gains = [], []
    while sim.time_usec * 1e-6 <= t_end_s:
        t = sim.time_usec * 1e-6
        box = pair.step(0.0)
        for frame in box.gcs:
            for msg in parser.parse_buffer(frame) or []:
                sent.append((t, msg))
        gains.append((t, vehicle.controller.gains))
    return vehicle, sent, gains


@pytest.fixture(scope="module")
def coax_lost():
    return fly(((6.0, 6, 1.0),), START_S + 7.2)


def _texts(sent):
    """Whole texts (long ones come in 50-character chunks, reassembled as a ground station does)."""
    asm, out = TextAssembler(), []
    for t, m in sent:
        if m.get_type() == "STATUSTEXT" and (text := asm.feed(m)) is not None:
            out.append((t, m.severity, text))
    return out


def test_a_lost_coaxial_rotor_is_said_and_the_vehicle_lands(coax_lost):
    vehicle, sent, _ = coax_lost
    texts = _texts(sent)
    fault_t = START_S + 6.0
    lost = [(t, sev, text) for t, sev, text in texts if text.startswith("Motor 6 lost: effectiveness ")]
    assert lost and lost[0][1] == mavlink.MAV_SEVERITY_CRITICAL and lost[0][0] - fault_t < 0.2
    assert float(lost[0][2].split()[-1]) < 0.25
    infeasible = [(t, sev, text) for t, sev, text in texts if "hover infeasible" in text]
    assert infeasible and infeasible[0][1] == mavlink.MAV_SEVERITY_CRITICAL and infeasible[0][2].startswith("FTC: landing: ")
    assert infeasible[0][0] - fault_t < 0.5                     # says so within 0.5 s
    assert vehicle.commander.mode is FlightMode.LAND
    assert not [text for _, _, text in texts if text.startswith(("Motor 1", "Motor 2", "Motor 3", "Motor 4"))]


def test_effectiveness_is_streamed_at_10_hz_and_the_motor_health_bit_follows(coax_lost):
    _, sent, _ = coax_lost
    fault_t = START_S + 6.0
    eff6 = [(t, m.value) for t, m in sent if m.get_type() == "NAMED_VALUE_FLOAT" and m.name == "MOT6_EFF"]
    names = {m.name for _, m in sent if m.get_type() == "NAMED_VALUE_FLOAT" and m.name.endswith("_EFF")}
    assert names == {f"MOT{i}_EFF" for i in range(1, 7)}
    in_air = [t for t, _ in eff6 if START_S + 2.0 <= t < START_S + 3.0]
    assert len(in_air) >= 10                                     # >= 10 Hz
    assert all(0.0 <= v <= 1.0 for _, v in eff6)
    assert [v for t, v in eff6 if t < fault_t][-1] > 0.9 and eff6[-1][1] < 0.25
    bit = mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    health = [(t, bool(m.onboard_control_sensors_health & bit)) for t, m in sent if m.get_type() == "SYS_STATUS"]
    assert all(ok for t, ok in health if START_S < t < fault_t)
    assert not health[-1][1]


def test_gains_are_fast_until_the_fault_and_fault_tolerant_from_it(coax_lost):
    _, sent, gains = coax_lost
    fast, tolerant = load_gains("at2fbc", config_path("controllers", "at2fbc_fast.yaml")), load_gains("at2fbc")
    fault_t = START_S + 6.0
    corner = START_S + 5.0                  # the climb turns into the first leg: the manoeuvre guard
    assert all(g == fast for t, g in gains if START_S + 0.2 < t < corner - 0.1 or corner + 0.2 < t < fault_t)
    assert all(g == tolerant for t, g in gains if corner + 0.01 < t < corner + 0.14)
    switched = next(t for t, g in gains if g == tolerant and t > corner + 1.0)
    assert 0.0 < switched - fault_t < 0.04                       # within 40 ms of the fault


def test_without_ftc_the_vehicle_only_reports():
    vehicle, sent, gains = fly(((6.0, 6, 1.0),), START_S + 6.6, ftc=False)
    texts = _texts(sent)
    assert any(text.startswith("Motor 6 lost") for _, _, text in texts)
    assert any("monitor only" in text for _, _, text in texts)
    assert vehicle.commander.mode is FlightMode.MISSION
    tolerant = load_gains("at2fbc")
    assert all(g == tolerant for _, g in gains)


def test_a_settled_peripheral_loss_flies_the_recovered_gains():
    """Task 1's faults: fault-tolerant gains from the fault, the recovered ones (a lower rate bound
    for the ~0.02 N m left) once rotors 1 and 2 have been LOST for 2 s, with a NOTICE saying so."""
    fault_s = 15.0
    vehicle, sent, gains = fly(((fault_s, 1, 0.95), (fault_s, 2, 0.95), (fault_s, 5, 0.5)), START_S + fault_s + 2.6)
    tolerant = load_gains("at2fbc")
    recovered = load_gains("at2fbc", config_path("controllers", "at2fbc_recovered.yaml"))
    assert recovered.rate_max < tolerant.rate_max
    fault_t = START_S + fault_s
    texts = _texts(sent)
    lost = [t for t, _, text in texts if text.startswith(("Motor 1 lost", "Motor 2 lost"))]
    settled = [(t, sev) for t, sev, text in texts if text == "FTC: rotor estimate settled: recovered gains"]
    assert len(lost) == 2 and len(settled) == 1 and settled[0][1] == mavlink.MAV_SEVERITY_NOTICE
    assert 2.0 <= settled[0][0] - max(lost) < 2.05
    assert all(g == tolerant for t, g in gains if fault_t + 0.04 < t < max(lost) + 1.99)
    assert all(g == recovered for t, g in gains if settled[0][0] + 0.01 < t)
    assert not vehicle.pipeline.spinning and vehicle.commander.mode is not FlightMode.LAND
    # and the controller flies the direction-dependent rate bounds (no nose-down, no right roll left)
    assert vehicle.pipeline.fault_manager.rate_bounds(recovered.rate_max) == (-0.17, 0.12, -0.12, 0.17)
    assert vehicle.controller._rate_bounds == (-0.17, 0.12, -0.12, 0.17)
    # and the allocator cuts what only the lost rotors 1 and 2 give (Allocator.set_lost)
    assert vehicle.pipeline.fault_manager.allocation_lost() == (True, True, False, False)
