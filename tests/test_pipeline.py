"""The control step as a pure pipeline (autopilot/pipeline.py): one StepRecord per step, and the
wiring's streams carry exactly what the records say (the allocation's unallocated and saturated too)."""
import pytest

from autopilot.pipeline import IDLE_NORMALIZED, ZERO6
from mqshared.mavlink_ids import mavlink
from test_vehicle_hil import HilBench


def recording(bench):
    """Keep every StepRecord the vehicle's pipeline returns, by sim time in ms."""
    records, step = {}, bench.vehicle.pipeline.step

    def keep(*args, **kwargs):
        rec = step(*args, **kwargs)
        records[rec.time_usec // 1000] = rec
        return rec

    bench.vehicle.pipeline.step = keep
    return records


def test_records_on_the_ground_disarmed_then_idle():
    bench = HilBench()
    records = recording(bench)
    bench.step(20)
    rec = records[max(records)]
    assert not rec.commander.armed and rec.motors == ZERO6 and rec.wrench is None and rec.allocation is None
    assert bench.vehicle.last_step is rec
    assert bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mavlink.MAV_RESULT_ACCEPTED
    bench.step(5)
    rec = records[max(records)]
    assert rec.commander.armed and rec.commander.idle and rec.motors == (IDLE_NORMALIZED,) * 6
    assert rec.allocation is None


def test_streams_are_the_records_wrench_and_allocation():
    bench = HilBench()
    records = recording(bench)
    bench.step(50)
    assert bench.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mavlink.MAV_RESULT_ACCEPTED
    assert bench.command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 2.0) == mavlink.MAV_RESULT_ACCEPTED
    bench.step(400)
    floats = bench.sent("NAMED_VALUE_FLOAT")
    sat = bench.sent("NAMED_VALUE_INT")
    unal = [m for m in floats if m.name.endswith("_UNAL")]
    assert len(sat) >= 10 and len(unal) == 4 * len(sat)
    assert {b.time_boot_ms - a.time_boot_ms for a, b in zip(sat, sat[1:])} == {100}     # 10 Hz sim time
    for m in sat:
        alloc = records[m.time_boot_ms].allocation
        assert m.name == "MOT_SAT" and m.value == sum(1 << i for i, s in enumerate(alloc.saturated) if s)
    for m in unal:
        w = records[m.time_boot_ms].allocation.unallocated
        value = {"U1_UNAL": w.thrust_n, "U2_UNAL": w.roll_nm, "U3_UNAL": w.pitch_nm, "U4_UNAL": w.yaw_nm}[m.name]
        assert m.value == pytest.approx(value, rel=1e-6, abs=1e-9)          # float32 on the wire
    for m in (m for m in floats if m.name in ("U1", "U2", "U3", "U4")):
        w = records[m.time_boot_ms].wrench
        value = {"U1": w.thrust_n, "U2": w.roll_nm, "U3": w.pitch_nm, "U4": w.yaw_nm}[m.name]
        assert m.value == pytest.approx(value, rel=1e-6, abs=1e-9)
