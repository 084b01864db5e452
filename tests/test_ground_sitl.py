"""mq-sitl: the child command lines, and supervision tested with stand-in children."""
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from ground import sitl
from ground.sitl import SitlOptions, SitlPair

PY = sys.executable
SLEEPER = [PY, "-c", "import time; time.sleep(30)"]
DIES_3 = [PY, "-c", "import sys, time; time.sleep(0.3); print('first', file=sys.stderr); "
                    "print('estimator diverged', file=sys.stderr); sys.exit(3)"]
STUBBORN = [PY, "-c", "import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
                      "signal.signal(signal.SIGTERM, signal.SIG_IGN); print('ready', flush=True); time.sleep(30)"]


READY_SLEEPER = [PY, "-c", "import time; print('ready', flush=True); time.sleep(30)"]


class Lines:
    """The echo callback: the children's reader threads append, the test waits on the condition."""

    def __init__(self):
        self.lines = []
        self._changed = threading.Condition()

    def __call__(self, name, stream, line):
        with self._changed:
            self.lines.append((name, stream, line))
            self._changed.notify_all()

    def wait_for(self, text, timeout_s=10, count=1):
        with self._changed:
            seen = self._changed.wait_for(lambda: sum(text == line for _, _, line in self.lines) >= count,
                                          timeout_s)
        assert seen, f"no {text!r} from the child"


def test_child_command_lines_follow_the_contract():
    opts = SitlOptions(speedup=0, controller="pid", estimator="truth", seed=7, noise="off",
                       faults="configs/faults/task1.yaml", model="paper", gcs="127.0.0.1:14551")
    assert sitl.sim_command(opts, "py") == ["py", "-m", "sim", "--hil", "127.0.0.1:4560", "--speedup", "0",
                                            "--seed", "7", "--noise", "off", "--faults",
                                            "configs/faults/task1.yaml", "--model", "paper"]
    assert sitl.autopilot_command(opts, "py") == ["py", "-m", "autopilot", "--hil", "127.0.0.1:4560",
                                                  "--gcs", "127.0.0.1:14551", "--controller", "pid",
                                                  "--estimator", "truth"]
    d = SitlOptions()
    assert sitl.sim_command(d, "py")[3:] == ["--hil", "127.0.0.1:4560", "--speedup", "1", "--seed", "0",
                                             "--noise", "on", "--model", "rigid"]
    extra = SitlOptions(sim_args=("--init-yaw", "-0.8"))
    assert sitl.sim_command(extra, "py")[-2:] == ["--init-yaw", "-0.8"]
    assert sitl.sim_command(d)[0] == sys.executable


@pytest.mark.timeout(30)
def test_a_dying_child_is_reported_and_the_other_stopped():
    lines = Lines()
    pair = SitlPair([("sim", SLEEPER), ("autopilot", DIES_3)], echo=lines).start()
    t0 = time.monotonic()
    gone = pair.wait(timeout_s=10)
    assert gone is not None and (gone.name, gone.returncode) == ("autopilot", 3)
    assert gone.last_stderr == "estimator diverged"
    assert gone.describe() == "autopilot exited with code 3 (last stderr line: estimator diverged)"
    exits = pair.stop()
    assert time.monotonic() - t0 < 8
    sim_exit = next(e for e in exits if e.name == "sim")
    assert sim_exit.returncode is not None and sim_exit.returncode != 0     # ended by our SIGINT
    assert ("autopilot", "stderr", "first") in lines.lines


@pytest.mark.timeout(30)
def test_sigkill_when_sigint_and_sigterm_are_ignored():
    lines = Lines()
    pair = SitlPair([("stubborn", STUBBORN)], echo=lines).start()
    lines.wait_for("ready")
    t0 = time.monotonic()
    (exit_,) = pair.stop(sigint_wait_s=0.3, sigterm_wait_s=0.3, sigkill_wait_s=2.0)
    assert exit_.returncode == -signal.SIGKILL
    assert 0.6 <= time.monotonic() - t0 < 3.0
    assert exit_.describe().startswith("stubborn was killed by signal 9")


@pytest.mark.timeout(30)
def test_wait_times_out_and_stop_is_idempotent():
    pair = SitlPair([("a", SLEEPER)], echo=None).start()
    assert pair.wait(timeout_s=0.2) is None
    assert pair.stop()[0].returncode is not None
    assert pair.stop()[0].returncode is not None


@pytest.mark.timeout(30)
def test_run_reports_why_it_stopped(capsys):
    rc = sitl.run(SitlOptions(), commands=[("sim", SLEEPER), ("autopilot", DIES_3)], echo=None)
    out, err = capsys.readouterr()
    assert rc == 1
    assert "mavproxy.py --master=udpin:127.0.0.1:14550" in out
    assert 'add_any_connection("udpin://127.0.0.1:14550")' in out
    assert "QGroundControl  listens on UDP 14550" in out
    assert err.strip().splitlines()[-1] == ("mq-sitl: autopilot exited with code 3 (last stderr line: "
                                            "estimator diverged); stopping: sim (stopped)")


@pytest.mark.timeout(30)
def test_run_on_ctrl_c_stops_both_and_exits_0(capsys):
    # Ctrl-C once both children said they run (not after a guessed delay): the echo
    # callback runs on the reader threads; the signal is handled on the main thread.
    lines = Lines()

    def interrupt_when_both_ready():
        lines.wait_for("ready", timeout_s=20, count=2)
        os.kill(os.getpid(), signal.SIGINT)

    trigger = threading.Thread(target=interrupt_when_both_ready, daemon=True)
    trigger.start()
    rc = sitl.run(SitlOptions(), commands=[("sim", READY_SLEEPER), ("autopilot", READY_SLEEPER)], echo=lines)
    trigger.join(5.0)
    assert rc == 0
    assert capsys.readouterr().err.strip().splitlines()[-1] == \
        "mq-sitl: interrupted; stopping: sim (stopped), autopilot (stopped)"


@pytest.mark.timeout(30)
def test_cli_bad_input_is_one_line_exit_2(tmp_path):
    for argv, needle in ((["--faults", str(tmp_path / "none.yaml")], "none.yaml: file not found"),
                         (["--speedup", "-1"], "--speedup -1.0: expected a finite number >= 0"),
                         (["--gcs", "host:notaport"], "expected HOST:PORT"),
                         (["--model", "magic"], "invalid choice: 'magic'")):
        proc = subprocess.run([PY, "-m", "ground.sitl", *argv], capture_output=True, text=True, timeout=20)
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0], proc.stderr


@pytest.mark.timeout(30)
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_sigterm_or_sigint_to_the_launcher_stops_the_children(sig):
    code = ("import sys; from ground import sitl; "
            f"sys.exit(sitl.run(sitl.SitlOptions(), commands=[('sim', {SLEEPER!r}), ('autopilot', {SLEEPER!r})], "
            "echo=None))")
    # started as a shell script's `mq-sitl &` starts it: with SIGINT ignored
    proc = subprocess.Popen([PY, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    first = proc.stdout.readline()
    assert first.startswith("mq-sitl: started sim (pid ")
    pids = [int(part.split(")")[0]) for part in first.split("(pid ")[1:]]
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=15)
    assert proc.returncode == 0 and "interrupted; stopping: sim (stopped), autopilot (stopped)" in err
    for pid in pids:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
