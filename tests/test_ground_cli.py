"""mq-gcs against a scripted fake vehicle on loopback, and its error paths."""
import math
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from ground.cli import main
from ground.missions_format import load_mission, parse_wpl
from ground.tlog import read_tlog
from mqshared.mavlink_ids import SIM_COMPONENT
from test_ground_fakevehicle import FakeVehicle

TASK1 = "configs/missions/task1_rectangle.yaml"


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def run(fake, *argv):
    return main(["--connect", f"udpout:127.0.0.1:{fake.port}", "--connect-timeout", "3", *argv])


def one_line(err):
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.timeout(20)
def test_status_once_shows_mode_position_rotors_faults(capsys):
    with FakeVehicle() as fake:
        assert run(fake, "status", "--once") == 0
    out = capsys.readouterr().out
    assert "mode HOLD  disarmed  on ground" in out
    assert "position N 1.000 E 2.000 alt 0.000 m" in out
    assert "attitude roll 0.57 pitch -1.15 yaw 11.46 deg" in out
    assert "rotors 1..6 W/W_max 0.000 0.000 0.000 0.000 0.000 0.000" in out
    assert "faults none (all SIM_MOTn_LOSS = 0)" in out
    assert "tracking error 2.236 m (truth vs reference)" in out   # truth at home, reference at (1, 2, 0)


@pytest.mark.timeout(20)
def test_status_over_udpin_with_the_vehicle_pushing(capsys):
    port = free_port()
    with FakeVehicle(gcs=("127.0.0.1", port)):
        assert main(["--connect", f"udpin:127.0.0.1:{port}", "status", "--once"]) == 0
    assert "mode HOLD" in capsys.readouterr().out


@pytest.mark.timeout(20)
def test_arm_accepted_and_gcs_heartbeat_sent(capsys):
    with FakeVehicle() as fake:
        assert run(fake, "arm") == 0
        assert fake.armed
        hb = fake.got("HEARTBEAT")[0]
        assert (hb.get_srcSystem(), hb.get_srcComponent()) == (255, 190)
        cmd = fake.got("COMMAND_LONG")[0]
        assert (cmd.target_system, cmd.target_component, cmd.command, cmd.param1) == (1, 1, 400, 1.0)
        assert run(fake, "disarm") == 0 and not fake.armed
    assert capsys.readouterr().out.splitlines() == ["armed", "disarmed"]


@pytest.mark.timeout(20)
@pytest.mark.parametrize("reason", ["Arming denied: estimator not ready",
                                    "Arming denied: the HIL link is not connected (no HIL_SENSOR for 2.0 s)"])
def test_arm_refusal_prints_the_vehicles_reason(capsys, reason):
    with FakeVehicle(refuse_arm=reason) as fake:       # the second reason comes in two chunks
        assert run(fake, "arm") == 1
        assert not fake.armed
    line = one_line(capsys.readouterr().err)
    assert line == f"mq-gcs: MAV_CMD_COMPONENT_ARM_DISARM refused (DENIED): {reason}"


@pytest.mark.timeout(20)
def test_command_without_ack_times_out_with_a_named_wait(capsys):
    with FakeVehicle(answer_commands=False) as fake:
        t0 = time.monotonic()
        assert run(fake, "takeoff", "5") == 1
        assert time.monotonic() - t0 < 8
        sent = fake.wait_got("COMMAND_LONG", 4)
    assert len(fake.got("COMMAND_LONG")) == 4
    assert [m.confirmation for m in sent] == [0, 1, 2, 3]
    assert sent[0].param7 == 5.0 and math.isnan(sent[0].param4)
    assert "no COMMAND_ACK for MAV_CMD_NAV_TAKEOFF from system 1 component 1" in one_line(capsys.readouterr().err)


@pytest.mark.timeout(30)
def test_params_list_get_set_on_both_components(capsys):
    with FakeVehicle() as fake:
        assert run(fake, "params", "list") == 0
        out = capsys.readouterr().out.splitlines()
        assert len(out) == 21
        assert out[0].split() == ["vehicle", "MIS_TAKEOFF_ALT", "2.5"]
        assert out[2].split() == ["vehicle", "COM_DL_LOSS_T", "10"]
        assert sum(line.startswith("sim ") for line in out) == 18
        assert run(fake, "params", "list", "--component", "sim") == 0
        assert len(capsys.readouterr().out.splitlines()) == 18
        assert run(fake, "params", "get", "SIM_MOT1_AT_S") == 0
        assert capsys.readouterr().out.split() == ["sim", "SIM_MOT1_AT_S", "-1"]
        assert run(fake, "params", "set", "NAV_ACC_RAD", "0.5") == 0
        assert fake.vparams.store.get("NAV_ACC_RAD") == 0.5
        assert run(fake, "params", "set", "SIM_MOT2_LOSS", "2") == 1
        assert fake.sparams.store.get("SIM_MOT2_LOSS") == 0.0
        err = one_line(capsys.readouterr().err)
        assert err.startswith("mq-gcs: SIM_MOT2_LOSS = 2 refused, it stays 0: SIM_MOT2_LOSS: 2 outside [0, 1]")
        assert run(fake, "params", "get", "NO_SUCH") == 1
        assert "no parameter NO_SUCH on system 1" in one_line(capsys.readouterr().err)


@pytest.mark.timeout(30)
def test_mission_upload_download_clear(tmp_path, capsys):
    items = load_mission(TASK1)
    with FakeVehicle() as fake:
        assert run(fake, "mission", "upload", TASK1) == 0
        assert [(m.seq, m.command, m.x, m.y, m.z) for m in fake.mission] == \
               [(i.seq, i.command, i.x, i.y, i.z) for i in items]
        assert len(fake.got("MISSION_COUNT")) == 1
        out = tmp_path / "down.txt"
        assert run(fake, "mission", "download", str(out)) == 0
        back = parse_wpl(out.read_text(), str(out))
        assert back.home is not None and (back.home.x, back.home.y) == (357058000, 45419000)
        assert [(i.command, i.frame, i.x, i.y, i.z, i.param2) for i in back.items] == \
               [(i.command, i.frame, i.x, i.y, i.z, pytest.approx(i.param2)) for i in items]
        assert run(fake, "mission", "clear") == 0 and fake.mission == []
    assert "uploaded 11 items" in capsys.readouterr().out


@pytest.mark.timeout(30)
@pytest.mark.parametrize("options", [{"drop_counts": 1}, {"legacy_requests": True}])
def test_mission_upload_survives_a_lost_count_and_legacy_requests(options, capsys):
    with FakeVehicle(**options) as fake:
        assert run(fake, "mission", "upload", "configs/missions/task1_rectangle.txt") == 0
        assert len(fake.mission) == 11 and fake.mission[1].x == 357058000
        assert len(fake.got("MISSION_COUNT")) == (2 if options.get("drop_counts") else 1)
        assert {m.get_type() for m in fake.got("MISSION_ITEM_INT")} == {"MISSION_ITEM_INT"}


@pytest.mark.timeout(30)
def test_mission_rejected_by_the_vehicle_names_result_and_reason(capsys):
    with FakeVehicle(reject_seq=3) as fake:
        assert run(fake, "mission", "upload", TASK1) == 1
        assert fake.mission == []
    assert one_line(capsys.readouterr().err) == (
        "mq-gcs: the vehicle rejected the mission upload (INVALID_PARAM4): "
        "mission item 3: param4 yaw out of range")


@pytest.mark.timeout(30)
def test_fault_inject_and_clear(capsys):
    with FakeVehicle() as fake:
        store = fake.sparams.store
        assert run(fake, "fault", "inject", "--motor", "1", "--off") == 0
        assert store.get("SIM_MOT1_LOSS") == 1.0
        inj = fake.got("COMMAND_LONG")[-1]
        assert (inj.target_component, inj.command, inj.param1, inj.param2, inj.param3) == (SIM_COMPONENT, 420, 101, 1, 1)
        assert run(fake, "fault", "inject", "--motor", "5", "--loss", "0.5") == 0
        assert store.get("SIM_MOT5_LOSS") == 0.5
        assert run(fake, "fault", "inject", "--motor", "2", "--loss", "0.95", "--at", "15") == 0
        assert store.get("SIM_MOT2_TLOSS") == pytest.approx(0.95) and store.get("SIM_MOT2_AT_S") == 15.0
        assert run(fake, "status", "--once") == 0
        assert "faults motor 1 beta 1.00, motor 5 beta 0.50" in capsys.readouterr().out
        assert run(fake, "fault", "clear") == 0
        assert all(store.get(f"SIM_MOT{m}_LOSS") == 0.0 and store.get(f"SIM_MOT{m}_AT_S") == -1.0
                   for m in range(1, 7))


@pytest.mark.timeout(30)
def test_fly_follows_the_mission_to_touchdown(tmp_path, capsys):
    tlog = tmp_path / "fly.tlog"
    with FakeVehicle() as fake:
        rc = main(["--connect", f"udpout:127.0.0.1:{fake.port}", "--tlog", str(tlog), "fly", TASK1,
                   "--timeout", "20"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "uploaded 11 items" in out and "mission started" in out
    assert "item 11 of 11" in out and "landed and disarmed: mission complete" in out
    assert "vehicle says: landed, disarmed" in out
    msgs = read_tlog(tlog)
    kinds = {(m.get_srcComponent(), m.get_type()) for m in msgs}
    assert (190, "HEARTBEAT") in kinds and (1, "MISSION_ITEM_REACHED") in kinds
    assert (SIM_COMPONENT, "HIL_STATE_QUATERNION") in kinds and (190, "MISSION_ITEM_INT") in kinds


@pytest.mark.timeout(30)
def test_fly_as_a_library_reports_the_start():
    from ground import flying
    from ground.connection import Connection
    starts, said = [], []
    with FakeVehicle() as fake, Connection(f"udpout:127.0.0.1:{fake.port}") as conn:
        conn.start_heartbeat()
        conn.wait_heartbeat(3)
        result = flying.fly(conn, load_mission("configs/missions/task4_hold.yaml"), timeout_s=10,
                            say=said.append, on_start=starts.append)
    assert result.completed and result.reason == "mission complete" and result.total == 3
    assert len(starts) == 1 and starts[0] == result.start_sim_s and starts[0] > 0
    assert any(line.startswith("item ") for line in said)


@pytest.mark.timeout(30)
def test_fly_fails_when_the_vehicle_disarms_early(capsys):
    with FakeVehicle(disarm_at_seq=4) as fake:
        assert run(fake, "fly", TASK1, "--timeout", "10") == 1
    captured = capsys.readouterr()
    assert "vehicle says: failsafe: HIL link lost, disarmed" in captured.out
    assert one_line(captured.err) == \
        "mq-gcs: the vehicle disarmed at item 5 of 11 before the mission was complete"


@pytest.mark.timeout(20)
def test_log_records_a_tlog(tmp_path, capsys):
    path = tmp_path / "rec.tlog"
    with FakeVehicle() as fake:
        assert run(fake, "log", str(path), "--duration", "0.5") == 0
    msgs = read_tlog(path)
    assert sum(m.get_type() == "ATTITUDE" for m in msgs) >= 5
    assert f"recorded {len(msgs)} messages" in capsys.readouterr().out


@pytest.mark.timeout(10)
def test_no_vehicle_fails_within_the_timeout_in_one_line(capsys):
    port = free_port()
    t0 = time.monotonic()
    rc = main(["--connect", f"udpin:127.0.0.1:{port}", "--connect-timeout", "1", "status", "--once"])
    assert rc == 1 and time.monotonic() - t0 < 2.5
    assert one_line(capsys.readouterr().err) == \
        f"mq-gcs: no HEARTBEAT from system 1 on udpin:127.0.0.1:{port} within 1 s"


@pytest.mark.parametrize("argv, needle", [
    (["mission", "upload", "nowhere.yaml"], "nowhere.yaml: file not found"),
    (["fly", "configs/missions/README.md"], "unknown mission format"),
    (["fault", "inject", "--motor", "7", "--off"], "motor 7: expected 1..6"),
    (["fault", "inject", "--motor", "1", "--loss", "nan"], "expected a number in [0, 1]"),
    (["takeoff", "high"], "expected a positive number"),
    (["--connect", "serial:/dev/x", "arm"], "expected udpin:HOST:PORT"),
    (["report", "nowhere.tlog"], "nowhere.tlog: file not found"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, needle):
    assert main(argv) == 2
    assert needle in one_line(capsys.readouterr().err)


@pytest.mark.timeout(30)
def test_console_entry_points_as_a_user_sees_them(tmp_path):
    bad = subprocess.run([sys.executable, "-m", "ground", "mission", "upload", str(tmp_path / "x.yaml")],
                         capture_output=True, text=True, timeout=20)
    assert bad.returncode == 2 and one_line(bad.stderr).endswith("x.yaml: file not found")
    port = free_port()
    none = subprocess.run([sys.executable, "-m", "ground", "--connect", f"udpin:127.0.0.1:{port}",
                           "--connect-timeout", "0.5", "arm"], capture_output=True, text=True, timeout=20)
    assert none.returncode == 1 and "no HEARTBEAT from system 1" in one_line(none.stderr)


def test_mission_convert_writes_the_committed_example(tmp_path, capsys):
    out = tmp_path / "t1.txt"
    assert main(["mission", "convert", TASK1, str(out), "--home", "35.7058,4.5419,470"]) == 0
    assert out.read_text() == Path("configs/missions/task1_rectangle.txt").read_text()
    assert main(["mission", "convert", TASK1, str(out), "--home", "1,2"]) == 2


@pytest.mark.timeout(30)
def test_live_status_refreshes_until_ctrl_c():
    with FakeVehicle() as fake:
        proc = subprocess.Popen([sys.executable, "-m", "ground", "--connect", f"udpout:127.0.0.1:{fake.port}",
                                 "status"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # Ctrl-C once two refreshes have been read (not after a guessed delay); each readline
        # is bounded by a reader thread's queue.
        lines = queue.Queue()
        threading.Thread(target=lambda: [lines.put(ln) for ln in proc.stdout], daemon=True).start()
        seen = []
        while sum("mode HOLD" in ln for ln in seen) < 2:
            seen.append(lines.get(timeout=15))
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=10)
    out = "".join(seen)
    assert proc.returncode == 0 and err == ""
    assert out.count("mode HOLD") == 2 and out.count("-" * 40) >= 1
