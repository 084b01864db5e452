"""The relaxed hover through the vehicle (issue 11): sim and vehicle in one process, EKF on noisy
sensors, --ftc. Rotors 1 and 3 are lost in hover; the FDI decides, the fault manager enters SPIN,
the vehicle spins and holds, HEARTBEAT says SPIN, and LAND (or RTL) then lands and disarms while
spinning."""
import numpy as np
import pytest

from ground.statustext import TextAssembler
from mqshared.flight_modes import MODES
from mqshared.mavlink_ids import mavlink
from sim.faults import FaultEvent, FaultSchedule

from mission_wire import mission_pair

START_S, LOSS_S, LAND_S = 3.0, 13.0, 21.0
SPIN_MODE = next(m.custom_mode for m in MODES if m.name == "SPIN")
MODE = {name: next(m.custom_mode for m in MODES if m.name == name) for name in ("LAND", "RTL")}


def fly(command: str = "land"):
    schedule = FaultSchedule((FaultEvent(LOSS_S, 1, 1.0), FaultEvent(LOSS_S, 3, 1.0)))
    sim, vehicle, pair, parser = mission_pair(schedule, "task4_hold.yaml", "ekf", True, START_S)
    assembler, texts, beats, rows = TextAssembler(), [], [], []
    landing = False
    while sim.time_usec * 1e-6 <= LAND_S + 35.0:
        box = pair.step(0.0)
        t, truth = sim.time_usec * 1e-6, sim.plant.truth()
        for frame in box.gcs:
            for msg in parser.parse_buffer(frame) or []:
                if msg.get_type() == "STATUSTEXT":
                    text = assembler.feed(msg)
                    if text is not None:
                        texts.append(text)
                elif msg.get_type() == "HEARTBEAT":
                    beats.append((t, msg.custom_mode, bool(msg.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)))
        rows.append((t, *truth.p_W_m, truth.omega_B_rad_s[2]))
        if not landing and t >= LAND_S:
            landing = True
            assert getattr(vehicle.commander, command)().ok
        if landing and not vehicle.commander.armed:
            break
    return vehicle, texts, beats, np.array(rows), sim


@pytest.fixture(scope="module", params=["land", "rtl"])
def flight(request):
    return (request.param, *fly(request.param))


def test_the_vehicle_spins_holds_and_says_so(flight):
    _, vehicle, texts, beats, rows, sim = flight
    assert not sim.plant.crashed
    assert any(t.startswith("FTC: relaxed hover:") for t in texts), texts
    assert sum(t.startswith("Relaxed hover: spinning at +10 rad/s") and "yaw references ignored" in t
               for t in texts) == 1
    held = (rows[:, 0] >= LOSS_S + 5.0) & (rows[:, 0] < LAND_S)
    assert np.hypot(rows[held, 1], rows[held, 2]).max() < 0.5
    assert np.abs(rows[held, 3] + 3.0).max() < 0.3
    assert rows[held, 4] == pytest.approx(10.0, abs=0.5)
    modes = {m for t, m, armed in beats if LOSS_S + 1.0 < t < LAND_S and armed}
    assert modes == {SPIN_MODE}


def test_land_or_rtl_while_spinning_shows_the_mode_touches_down_and_disarms(flight):
    command, vehicle, texts, beats, rows, sim = flight
    assert {m for t, m, armed in beats if t > LAND_S + 0.1 and armed} == {MODE[command.upper()]}
    after = rows[:, 0] > LAND_S
    assert np.hypot(rows[after, 1], rows[after, 2]).max() < 0.5 and not sim.plant.crashed
    assert "Disarmed: landed" in texts and not vehicle.commander.armed
    assert rows[-1, 3] == 0.0 and rows[-1, 4] == 0.0          # resting on the ground, not spinning
