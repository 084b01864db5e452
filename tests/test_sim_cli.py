"""mq-sim's command line: user mistakes are one line and exit 2; feasibility and selfcheck answer."""
import math
import signal
import subprocess
import sys
import time

import pytest

from mqshared.mavlink_ids import mavlink
from mqshared.udp_link import UdpLink
from sim.cli import main


def free_port():
    probe = UdpLink()
    port = probe.local_address[1]
    probe.close()
    return port


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("argv,needle", [
    (("--bogus",), "unrecognized arguments: --bogus"),
    (("--speedup", "-1"), "--speedup"),
    (("--model", "quantum"), "--model"),
    (("--noise", "maybe"), "--noise"),
    (("--init-pos", "1,2"), "--init-pos"),
    (("--init-pos", "0,0,5"), "below the ground"),
    (("--hil", "localhost:99999"), "port must be 0..65535 (0: any free port)"),
    (("--faults", "/nonexistent.yaml"), "/nonexistent.yaml: file not found"),
    (("--airframe", "configs/sim/default.yaml"), "unknown key"),
    (("feasibility", "--loss", "7=1"), "motor must be 1..6"),
    (("feasibility", "--loss", "1=2"), "loss must be in [0, 1]"),
    (("feasibility", "--loss", "1=1", "--faults", "configs/faults/task1.yaml"), "not allowed with"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("mq-sim: ") and needle in err


def test_bad_fault_file_names_file_and_key(capsys, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("faults:\n  - {t_s: 1.0, motor: 7, loss: 0.5}\n")
    code, _, err = run(capsys, "--faults", str(bad))
    assert code == 2 and err == f"mq-sim: {bad}: faults[0].motor: 7 is above the maximum 6\n"


def test_bad_sim_config_names_file_and_key(capsys, tmp_path):
    text = open("configs/sim/default.yaml").read().replace("hil_rate_hz: 250", "hil_rate_hz: 300")
    bad = tmp_path / "sim.yaml"
    bad.write_text(text)
    code, _, err = run(capsys, "--config", str(bad))
    assert code == 2 and err.startswith(f"mq-sim: {bad}: hil_rate_hz:") and err.count("\n") == 1


def test_feasibility_answers(capsys):
    code, out, _ = run(capsys, "feasibility", "--loss", "1=1,3=1")
    assert code == 1 and "hover: INFEASIBLE (no roll torque)" in out
    code, out, _ = run(capsys, "feasibility", "--faults", "configs/faults/task1.yaml")
    assert code == 0 and out.count("hover: FEASIBLE") == 2 and "from t=15.000 s" in out
    assert "thrust margin max U1 / (m g) = 1.481" in out
    code, out, _ = run(capsys, "feasibility", "--faults", "configs/faults/task4.yaml")
    assert code == 1 and "from t=30.000 s" in out and "INFEASIBLE (no roll torque)" in out


def test_selfcheck_passes(capsys):
    code, out, _ = run(capsys, "selfcheck")
    assert code == 0 and out.splitlines()[-1] == "selfcheck: PASS (8/8)"


@pytest.mark.e2e
@pytest.mark.timeout(60)
def test_python_m_sim_runs_lockstep_and_reports(tmp_path):
    """The real program: start, lock on a HEARTBEAT, run 0.5 s of sim time, print the summary."""
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "sim", "--hil", f"127.0.0.1:{port}", "--duration", "0.5",
                             "--speedup", "0", "--init-yaw", "-0.8", "--faults", "configs/faults/task1.yaml"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    link = UdpLink(peer=("127.0.0.1", port))
    hb = mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_HEXAROTOR, mavlink.MAV_AUTOPILOT_GENERIC, 0, 0, 0, 3)
    answered, first_yaw = 0, None
    deadline = time.monotonic() + 30
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            if not answered:
                link.send(hb)
            for msg in link.recv(0.2):
                if msg.get_type() == "HIL_STATE_QUATERNION" and first_yaw is None:
                    w, x, y, z = msg.attitude_quaternion
                    first_yaw = 2.0 * math.atan2(z, w)
                if msg.get_type() == "HIL_SENSOR":
                    link.send(mavlink.MAVLink_hil_actuator_controls_message(
                        msg.time_usec, [0.0] * 16, 0, mavlink.HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP))
                    answered += 1
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
        link.close()
    assert proc.returncode == 0, err
    assert answered == 125 and first_yaw == pytest.approx(-0.8, abs=1e-6)
    last = out.strip().splitlines()[-1]
    assert last.startswith("sim: done at t=0.500 s sim, 500 steps") and "no crash" in last


@pytest.mark.e2e
@pytest.mark.timeout(60)
def test_sigterm_while_waiting_for_the_autopilot_ends_with_the_summary():
    proc = subprocess.Popen([sys.executable, "-m", "sim", "--hil", f"127.0.0.1:{free_port()}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = proc.stdout.readline()
        assert "waiting for an autopilot HEARTBEAT" in first
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0 and err == ""
    assert out.strip().splitlines()[-1].startswith("sim: done at t=0.000 s sim, 0 steps")


@pytest.mark.timeout(60)
def test_start_on_stdin_holds_the_link_until_the_line_and_refuses_a_closed_input():
    """mq-scenario starts the sim early and releases it after the upload: before the line the
    sim is bound but sends nothing, whatever calls it; the line starts lockstep at once with
    the autopilot whose HEARTBEAT waited in the socket; EOF instead of a line is no start."""
    port = free_port()
    argv = [sys.executable, "-m", "sim", "--hil", f"127.0.0.1:{port}", "--start-on-stdin"]
    proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    autopilot = UdpLink(peer=("127.0.0.1", port))
    hb = mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_HEXAROTOR, mavlink.MAV_AUTOPILOT_GENERIC,
                                           0, 0, mavlink.MAV_STATE_STANDBY, 3)
    try:
        for _ in range(15):                            # calls while the sim loads, then holds
            autopilot.send(hb)
            assert autopilot.recv(0.1) == []
        proc.stdin.write("start\n")
        proc.stdin.flush()
        sensors = []
        deadline = time.monotonic() + 5.0
        while not sensors and time.monotonic() < deadline:
            sensors = [m for m in autopilot.recv(0.2) if m.get_type() == "HIL_SENSOR"]
        assert sensors and sensors[0].time_usec == 0    # no further HEARTBEAT was needed
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=10)
    finally:
        autopilot.close()
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0
    closed = subprocess.run(argv, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=30)
    assert closed.returncode == 1
    assert closed.stderr.strip() == "mq-sim: standard input closed before the start line: not starting"
