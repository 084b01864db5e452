"""Figures: a smoke test on two synthetic Task-1-like flights (two "controllers" overlaid)."""
import math

import pytest

from ground import modes
from ground.cli import main
from ground.flightlog import FlightLog, extract
from ground.plot import plot, plot_logs
from ground.tlog import read_tlog
from ground.tlog import TlogWriter
from mqshared.geo import GeoOrigin
from mqshared.mavlink_ids import SIM_COMPONENT, mavlink
from mqshared.rotations import quat_from_euler

HOME = GeoOrigin(35.7058, 4.5419, 470.0)
START_S = 3.0       # sim time at which the mission starts


def rectangle(t):
    """DESIGN 6 Task 1 reference (x, y, altitude) at mission time t."""
    def ramp(a, b, v0, v1):
        return v0 + (v1 - v0) * min(max((t - a) / (b - a), 0.0), 1.0)
    x = ramp(5, 10, 0, 4) if t < 15 else ramp(15, 20, 4, 0)
    y = ramp(10, 15, 0, 3) if t < 20 else ramp(20, 25, 3, 0)
    return x, y, ramp(0, 5, 0, 3)


def write_flight(path, lag_s, with_u=True):
    ap, sim = mavlink.MAVLink(None, 1, 1), mavlink.MAVLink(None, 1, SIM_COMPONENT)
    w = TlogWriter(path)
    w.write(mavlink.MAVLink_home_position_message(round(HOME.lat_deg * 1e7), round(HOME.lon_deg * 1e7),
                                                  round(HOME.alt_m * 1e3), 0, 0, 0, [1, 0, 0, 0], 0, 0, 0).pack(ap))
    p = [0.0, 0.0, 0.0]
    dt = 0.02
    for i in range(int(35 / dt)):
        t = i * dt
        tm = t - START_S
        ref = rectangle(max(tm, 0.0))
        p = [pk + (rk - pk) * dt / lag_s for pk, rk in zip(p, ref)]
        ms = round(t * 1000)
        if i % 50 == 0:
            base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (mavlink.MAV_MODE_FLAG_SAFETY_ARMED if tm >= 0 else 0)
            sub = modes.SUB_MISSION if tm >= 0 else modes.SUB_LOITER
            w.write(mavlink.MAVLink_heartbeat_message(13, 0, base, modes.encode(4, sub), 4, 3).pack(ap))
        w.write(mavlink.MAVLink_position_target_local_ned_message(
            ms, 1, 0, ref[0], ref[1], -ref[2], 0, 0, 0, 0, 0, 0, 0.2 if tm >= 0 else 0.0, 0).pack(ap))
        lat, lon, alt = HOME.to_geodetic(p[0], p[1], -p[2])
        yaw = 0.2 * (1 - math.exp(-max(tm, 0) / lag_s))
        q = quat_from_euler(0.02 * math.sin(t), -0.03 * math.sin(0.7 * t), yaw)
        w.write(mavlink.MAVLink_hil_state_quaternion_message(
            round(t * 1e6), q, 0, 0, 0, round(lat * 1e7), round(lon * 1e7), round(alt * 1e3),
            0, 0, 0, 0, 0, 0, 0, 0).pack(sim))
        lost = tm >= 15
        pwm = [1400 + (-300 if lost and m < 2 else 0) for m in range(4)] + [1700 + (100 if lost else 0)] * 2
        w.write(mavlink.MAVLink_servo_output_raw_message(round(t * 1e6), 0, *pwm, *[0] * 10).pack(ap))
        if with_u:
            for k, value in enumerate((24.0 + math.sin(t), 0.01 * math.sin(3 * t), 0.0, 0.002)):
                w.write(mavlink.MAVLink_named_value_float_message(ms, f"U{k + 1}".encode(), value).pack(ap))
        if abs(tm - 15.0) < dt / 2:
            for motor, beta in ((1, 0.95), (2, 0.95), (5, 0.5)):
                w.write(mavlink.MAVLink_param_value_message(f"SIM_MOT{motor}_LOSS".encode(), beta,
                                                            mavlink.MAV_PARAM_TYPE_REAL32, 18, motor).pack(sim))
            w.write(mavlink.MAVLink_statustext_message(4, b"fault: motor 1 loss 0.95", 0, 0).pack(sim))
    w.close()


@pytest.mark.timeout(60)
def test_figures_from_two_overlaid_logs(tmp_path):
    a, b = tmp_path / "at2fbc.tlog", tmp_path / "pid.tlog"
    write_flight(a, 0.3)
    write_flight(b, 1.0, with_u=False)
    paths = plot([a, b], tmp_path / "fig", labels=["AT2FBC", "PID"])
    names = [p.name for p in paths]
    assert names == ["position.png", "attitude.png", "path3d.png", "rotors.png", "controls.png", "faults.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000, p


@pytest.mark.timeout(60)
def test_plot_cli_and_caller_faults(tmp_path, capsys):
    a = tmp_path / "one.tlog"
    write_flight(a, 0.5, with_u=False)
    out = tmp_path / "figs"
    assert main(["plot", str(a), "--out", str(out)]) == 0
    printed = capsys.readouterr().out.split()
    assert [p.rsplit("/", 1)[1] for p in printed] == ["position.png", "attitude.png", "path3d.png",
                                                      "rotors.png", "faults.png"]
    paths = plot([a], tmp_path / "g", faults=[(START_S + 15.0, 3, 1.0)])
    assert paths[-1].name == "faults.png" and paths[-1].stat().st_size > 10_000
    assert main(["plot", str(a), "--labels", "x,y"]) == 2


@pytest.mark.timeout(60)
def test_plot_logs_draws_an_extracted_log_as_plot_draws_its_file(tmp_path):
    # mq-scenario hands the FlightLog its report used to plot_logs instead of reading the tlog again
    a = tmp_path / "one.tlog"
    write_flight(a, 0.5)
    paths = plot_logs([extract(read_tlog(a))], [str(a)], tmp_path / "f", ["AT2FBC"])
    assert [p.name for p in paths] == [p.name for p in plot([a], tmp_path / "g")]
    with pytest.raises(ValueError, match="^run/flight.tlog: the log needs the sim's HIL_STATE_QUATERNION"):
        plot_logs([FlightLog()], ["run/flight.tlog"], tmp_path / "h", ["x"])


def test_without_matplotlib_the_cli_says_install_the_plot_extra(tmp_path, capsys, monkeypatch):
    import sys
    a = tmp_path / "one.tlog"
    write_flight(a, 0.5, with_u=False)
    monkeypatch.setitem(sys.modules, "matplotlib", None)      # import matplotlib -> ImportError
    assert main(["plot", str(a), "--out", str(tmp_path / "f")]) == 1
    err = capsys.readouterr().err.strip()
    assert err == "mq-gcs: matplotlib is not installed: install the plot extra (pip install -e '.[plot]')"


def test_default_legend_names_tell_same_named_logs_apart():
    from pathlib import Path

    from ground.plot import default_labels
    assert default_labels([Path("runs/a.tlog"), Path("runs/b.tlog")]) == ["a", "b"]
    assert default_labels([Path("t/at2fbc/flight.tlog"), Path("t/bc/flight.tlog")]) == \
        ["at2fbc/flight", "bc/flight"]
    assert default_labels([Path("x/at2fbc/flight.tlog"), Path("y/at2fbc/flight.tlog")]) == \
        ["x/at2fbc/flight.tlog", "y/at2fbc/flight.tlog"]
