"""Sensor faults in the sim: schedule entries, SIM_*_FAIL parameters and MAV_CMD_INJECT_FAILURE."""
import textwrap

import pytest

from mqshared.mavlink_ids import SIM_COMPONENT, SYSTEM_ID, mavlink
from sim.app import build_simulation
from sim.faults import FaultSchedule, SensorFault, load_fault_schedule
from sim.link.services import SimServices
from sim.sensors import FAULT_GARBAGE, FAULT_OFF, FAULT_OK, FAULT_STUCK, FAULT_WRONG
from test_sim_faults import AF, CONFIG, command, handle

HOVER_M = (0.0, 0.0, -3.0)


def make_sim(schedule=None, seed=1):
    return build_simulation(CONFIG, AF, schedule=schedule, seed=seed, init_pos_ned_m=HOVER_M)


def readings(sim, seconds):
    """[(reading, gps or None)] over ``seconds``, motors off (the plant falls: values change)."""
    out = []
    for _ in range(round(seconds / (sim.period_usec * 1e-6))):
        _, r, g = sim.sense()
        out.append((r, g))
        sim.advance((0.0,) * 6)
    return out


def test_fault_kinds_are_mavlinks_failure_types():
    assert (FAULT_OK, FAULT_OFF, FAULT_STUCK, FAULT_GARBAGE, FAULT_WRONG) == (
        mavlink.FAILURE_TYPE_OK, mavlink.FAILURE_TYPE_OFF, mavlink.FAILURE_TYPE_STUCK,
        mavlink.FAILURE_TYPE_GARBAGE, mavlink.FAILURE_TYPE_WRONG)


def test_gps_off_stuck_wrong_and_drift():
    base = readings(make_sim(), 1.0)
    fixes = [g for _, g in base if g is not None]
    sim = make_sim()
    sim.params.set("SIM_GPS_FAIL", FAULT_OFF)
    assert all(g is None for _, g in readings(sim, 1.0))
    sim = make_sim()
    readings(sim, 0.25)
    sim.params.set("SIM_GPS_FAIL", FAULT_STUCK)
    stuck = [g for _, g in readings(sim, 0.5) if g is not None]
    assert len(stuck) == 5 and len({(g.lat_e7, g.lon_e7, g.alt_mm, g.vd_cm_s) for g in stuck}) == 1
    assert len({g.time_usec for g in stuck}) == 5
    sim = make_sim()
    sim.params.set("SIM_GPS_DRIFT", 2.0)
    sim.params.set("SIM_GPS_FAIL", FAULT_WRONG)          # 10 m jump north + 2 m/s
    wrong = [g for _, g in readings(sim, 1.0) if g is not None]
    o = sim.sensors.origin
    for good, bad in zip(fixes, wrong):
        dn = o.to_ned(bad.lat_e7 * 1e-7, bad.lon_e7 * 1e-7, 0.0)[0] - o.to_ned(good.lat_e7 * 1e-7, good.lon_e7 * 1e-7, 0.0)[0]
        assert dn == pytest.approx(10.0 + 2.0 * bad.time_usec * 1e-6, abs=0.02)
        assert bad.lon_e7 == good.lon_e7


def test_mag_and_baro_faults():
    base = readings(make_sim(), 0.5)
    sim = make_sim()
    sim.params.set("SIM_MAG_FAIL", FAULT_OFF)
    sim.params.set("SIM_BARO_FAIL", FAULT_WRONG)
    got = readings(sim, 0.5)
    assert not any(r.mag_fresh for r, _ in got)
    fresh = [(a, b) for (a, _), (b, _) in zip(base, got) if a.baro_fresh]
    assert fresh and all(b.pressure_alt_m - a.pressure_alt_m == pytest.approx(5.0, abs=1e-6) for a, b in fresh)
    sim = make_sim()
    sim.params.set("SIM_MAG_FAIL", FAULT_WRONG)
    sim.params.set("SIM_BARO_FAIL", FAULT_STUCK)
    got = readings(sim, 0.5)
    assert all(b.mag_B_gauss[1] - a.mag_B_gauss[1] == pytest.approx(0.15) for (a, _), (b, _) in zip(base, got))
    assert len({r.abs_pressure_hpa for r, _ in got}) == 1 and base[-1][0].abs_pressure_hpa != got[-1][0].abs_pressure_hpa


def test_imu_garbage_is_seeded_and_stuck_holds():
    runs = []
    for _ in range(2):
        sim = make_sim()
        readings(sim, 0.1)
        sim.params.set("SIM_ACC_FAIL", FAULT_GARBAGE)
        sim.params.set("SIM_GYR_FAIL", FAULT_STUCK)
        runs.append(readings(sim, 0.2))
    a, b = runs
    assert [r.accel_B_m_s2 for r, _ in a] == [r.accel_B_m_s2 for r, _ in b]
    assert max(abs(x) for r, _ in a for x in r.accel_B_m_s2) > 20.0
    assert len({r.gyro_B_rad_s for r, _ in a}) == 1


def test_unmodelled_faults_are_refused_with_a_reason():
    sim = make_sim()
    assert sim.params.set("SIM_ACC_FAIL", FAULT_OFF) == "SIM_ACC_FAIL: accel off is not simulated"
    assert sim.params.set("SIM_GYR_FAIL", FAULT_WRONG) == "SIM_GYR_FAIL: gyro wrong is not simulated"
    assert sim.params.get("SIM_ACC_FAIL") == 0 and sim.sensors.fault("accel") == FAULT_OK


@pytest.mark.parametrize("unit, ftype, instance, result, param", [
    (mavlink.FAILURE_UNIT_SENSOR_GPS, mavlink.FAILURE_TYPE_OFF, 0, mavlink.MAV_RESULT_ACCEPTED, "SIM_GPS_FAIL"),
    (mavlink.FAILURE_UNIT_SENSOR_MAG, mavlink.FAILURE_TYPE_WRONG, 1, mavlink.MAV_RESULT_ACCEPTED, "SIM_MAG_FAIL"),
    (mavlink.FAILURE_UNIT_SENSOR_BARO, mavlink.FAILURE_TYPE_STUCK, 0, mavlink.MAV_RESULT_ACCEPTED, "SIM_BARO_FAIL"),
    (mavlink.FAILURE_UNIT_SENSOR_ACCEL, mavlink.FAILURE_TYPE_GARBAGE, 0, mavlink.MAV_RESULT_ACCEPTED, "SIM_ACC_FAIL"),
    (mavlink.FAILURE_UNIT_SENSOR_GYRO, mavlink.FAILURE_TYPE_OFF, 0, mavlink.MAV_RESULT_UNSUPPORTED, "SIM_GYR_FAIL"),
    (mavlink.FAILURE_UNIT_SENSOR_GPS, mavlink.FAILURE_TYPE_SLOW, 0, mavlink.MAV_RESULT_UNSUPPORTED, "SIM_GPS_FAIL"),
    (mavlink.FAILURE_UNIT_SENSOR_GPS, mavlink.FAILURE_TYPE_OFF, 2, mavlink.MAV_RESULT_DENIED, "SIM_GPS_FAIL"),
])
def test_inject_failure_for_sensors(unit, ftype, instance, result, param):
    sim = make_sim()
    services = SimServices(sim, SYSTEM_ID, SIM_COMPONENT)
    replies = handle(services, command(mavlink.MAV_CMD_INJECT_FAILURE, unit, ftype, instance))
    assert replies[0].result == result
    accepted = result == mavlink.MAV_RESULT_ACCEPTED
    assert sim.params.get(param) == (ftype if accepted else 0)
    texts = [r.text for r in replies if r.get_type() == "STATUSTEXT"]
    assert bool(texts) != accepted
    if accepted:                     # the change is told and broadcast
        pending = services.pending()
        assert any(m.get_type() == "PARAM_VALUE" and m.param_id == param for m in pending)
        assert any(m.get_type() == "STATUSTEXT" and "fault" in m.text for m in pending)


def test_schedule_entries(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(textwrap.dedent("""\
        faults: []
        sensor_faults:
          - {t_s: 0.2, unit: gps, kind: wrong, value: 25.0}
          - {t_s: 0.5, unit: gps, kind: ok}
        """))
    schedule = load_fault_schedule(f)
    assert schedule.sensor_faults[0] == SensorFault(0.2, "gps", "wrong", 25.0)
    sim = make_sim(schedule)
    got = readings(sim, 0.8)
    base = readings(make_sim(), 0.8)
    o = sim.sensors.origin
    dn = [o.to_ned(g.lat_e7 * 1e-7, g.lon_e7 * 1e-7, 0)[0] - o.to_ned(h.lat_e7 * 1e-7, h.lon_e7 * 1e-7, 0)[0]
          for (_, g), (_, h) in zip(got, base) if g is not None]
    # An event acts from the first physics step at or after its time, so the fix sensed
    # at 0.2 s (before that step) is still good, and the one at 0.5 s still wrong.
    assert [round(x) for x in dn] == [0, 0, 0, 25, 25, 25, 0, 0]
    assert sim.params.get("SIM_GPS_GLITCH") == 25.0 and sim.params.get("SIM_GPS_FAIL") == 0
    bad = FaultSchedule(sensor_faults=(SensorFault(0.1, "accel", "off"),))
    sim = make_sim(bad)
    readings(sim, 0.2)
    assert any("accel off is not simulated" in text for _, text in sim.notices)


def test_a_scenarios_sensor_faults_reach_the_sims_schedule(tmp_path):
    from ground.scenario import load_scenario, sim_schedule_yaml
    scn, _ = load_scenario("configs/scenarios/ekf_gps_loss_10s.yaml")
    f = tmp_path / "faults.yaml"
    f.write_text(sim_schedule_yaml(scn))
    got = load_fault_schedule(f).sensor_faults
    assert got == (SensorFault(scn.start_at_s + 10.0, "gps", "off"), SensorFault(scn.start_at_s + 20.0, "gps", "ok"))
