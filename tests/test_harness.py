"""The in-process transport (mqharness) flies the same flight as the UDP pair."""
import json

import pytest

from ground.scenario_cli import main as scenario_main
from ground.tlog import read_tlog
from mqshared.mavlink_ids import SYSTEM_ID
from short_scenario import short_scenario

SHORT = short_scenario("short_transport", hold_s=0.5, duration_s=3.0, run_s=3.5, estimator="ekf", noise=True, seed=7,
                       start_at_s=2.5, faults=((1.5, 4, 0.3),), extra="expectations:\n  no_crash: true\n")
TIMINGS = {"rtf", "flight_wall_s", "wall_s"}


def vehicle_frames(path):
    """Every frame the vehicle and the sim sent (system SYSTEM_ID), in order: component, sequence
    number, type and payload. The ground's own frames (its 1 Hz wall-clock HEARTBEATs) are left out."""
    return [(m.get_srcComponent(), m.get_seq(), m.get_type(), bytes(m.get_payload()))
            for m in read_tlog(path) if m.get_srcSystem() == SYSTEM_ID]


@pytest.mark.e2e
def test_inprocess_and_udp_give_the_same_report_and_tlog(tmp_path):
    scenario = tmp_path / "short.yaml"
    scenario.write_text(SHORT)
    reports, frames = {}, {}
    for transport in ("udp", "inprocess"):
        out = tmp_path / transport
        assert scenario_main(["run", str(scenario), "--out", str(out), "--transport", transport,
                              "--no-figures"]) == 0
        report = json.loads((out / "report.json").read_text())
        reports[transport] = {k: v for k, v in report.items() if k not in TIMINGS}
        frames[transport] = vehicle_frames(out / "flight.tlog")
    assert reports["udp"] == reports["inprocess"]
    assert any(c["name"] == "no_crash" for c in reports["udp"]["expectations"])
    assert len(frames["udp"]) > 500
    assert frames["udp"] == frames["inprocess"]


def test_harness_refuses_a_hil_socket_and_bad_options(capsys):
    from mqharness.run import main
    assert main(["--hil", "127.0.0.1:4560"]) == 2
    assert "no HIL socket" in capsys.readouterr().err
    assert main(["--controller", "nope"]) == 2
    assert main(["--sim", "--seed", "-3"]) == 2
    err = capsys.readouterr().err
    assert err.count("mq-harness:") == 2 and "Traceback" not in err
