"""Hostile input files through the real CLI entry points: one short line on stderr, exit 2, fast and small.

Every format a program loads (scenario, mission YAML, QGC WPL, airframe, gains, sim
config, fault schedule, estimator and flight parameters) gets the three cases of
issue 14 (deep nesting, an alias bomb, non-finite numbers) and a battery of more
made from a valid file of that format. The files are generated here. The CLIs'
main() runs in-process with stderr captured (the loading code is the same one the
installed commands run); a few subprocesses check the real exit code and memory.
"""
import copy
import functools
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

import autopilot.app
import ground.scenario_cli
from autopilot.cli import main as autopilot_main
from ground.cli import main as gcs_main
from ground.scenario_cli import main as scenario_main
from mqshared.strict_yaml import MAX_FILE_BYTES
from sim import cli as sim_cli

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
MAX_LINE_CHARS = 200        # "one short line"
# CPU seconds a refusal may cost: a blow-up (an alias bomb, a quadratic scan) costs minutes, and
# 3 s leaves room for this VM's host, which ran up to ~4x slower on 2026-12-20 (one 1.0 s miss).
MAX_SECONDS = 3.0
MAX_RSS_MB = 100


def _free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# where mq-gcs would wait for a vehicle had it accepted the file (none is there)
NO_VEHICLE = ["--connect", f"udpin:127.0.0.1:{_free_udp_port()}", "--connect-timeout", "0.2"]


class Accepted(Exception):
    """Raised where a program would start flying: the file under test was accepted."""


@pytest.fixture(autouse=True)
def nothing_starts(monkeypatch):
    def accepted(*args, **kwargs):
        raise Accepted("the hostile file was accepted")
    monkeypatch.setattr(sim_cli, "UdpLink", accepted)
    monkeypatch.setattr(autopilot.app, "run", accepted)
    monkeypatch.setattr(ground.scenario_cli, "run_scenario", accepted)


# ---- the formats: a valid document, how a program loads a file, and numeric keys -----------

@functools.cache
def _parsed(path):
    return yaml.load((CONFIGS / path).read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def _yaml(path):
    return copy.deepcopy(_parsed(path))


def dump(doc):
    return yaml.dump(doc, Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper), sort_keys=False)


def _scenario_doc():
    doc = _yaml("scenarios/task1_rigid_ekf.yaml")
    doc["mission"] = str(CONFIGS / "missions" / doc["mission"].split("/")[-1])
    return doc


def _faults_doc():
    return {"faults": [{"t_s": 15.0, "motor": 1, "loss": 0.95}],
            "plant_changes": [{"t_s": 10.0, "mass_scale": 1.2, "inertia_scale": 1.2}]}


# name: (valid document, argv for a file, a numeric key that must be > 0, a bounded numeric key)
FORMATS = {
    "scenario": (_scenario_doc, lambda f: (scenario_main, ["run", f]), ("duration_s",), ("faults", 0, "t_s")),
    "mission": (lambda: _yaml("missions/task1_rectangle.yaml"),
                lambda f: (gcs_main, [*NO_VEHICLE, "mission", "upload", f]),
                ("takeoff", "alt_m"), ("waypoints", 0, "north_m")),
    "airframe": (lambda: _yaml("airframes/modified_quadrotor.yaml"), lambda f: (sim_cli.main, ["--airframe", f]),
                 ("mass_kg",), ("rotors", "speed_max_rad_s", 0)),
    "nominal airframe": (lambda: _yaml("autopilot/nominal_airframe.yaml"),
                         lambda f: (autopilot_main, ["--airframe", f]), ("mass_kg",), ("gravity_m_s2",)),
    "gains": (lambda: _yaml("controllers/pid.yaml"), lambda f: (autopilot_main, ["--controller", "pid", "--gains", f]),
              ("vel_max_xy",), ("pos_p_xy",)),
    "sim config": (lambda: _yaml("sim/default.yaml"), lambda f: (sim_cli.main, ["--config", f]),
                   ("physics_rate_hz",), ("home", "lat_deg")),
    "fault schedule": (_faults_doc, lambda f: (sim_cli.main, ["--faults", f]),
                       ("plant_changes", 0, "mass_scale"), ("faults", 0, "loss")),
    "fault feasibility": (_faults_doc, lambda f: (sim_cli.main, ["feasibility", "--faults", f]),
                          ("plant_changes", 0, "mass_scale"), ("faults", 0, "t_s")),
    "estimator config": (lambda: _yaml("autopilot/estimator.yaml"),
                         lambda f: (autopilot_main, ["--estimator-config", f]),
                         ("gravity_m_s2",), ("gravity_m_s2",)),
    "flight params": (lambda: _yaml("autopilot/flight.yaml"), lambda f: (autopilot_main, ["--flight", f]),
                      ("takeoff_alt_m",), ("takeoff_alt_m",)),
}

MARK = "__HOSTILE__"


def with_value(doc, key, raw):
    """The document as YAML text with ``raw`` (YAML source text) at ``key``."""
    node = doc
    for k in key[:-1]:
        node = node[k]
    node[key[-1]] = MARK
    return dump(doc).replace(f"'{MARK}'", raw).replace(MARK, raw)


def without(doc, key):
    node = doc
    for k in key[:-1]:
        node = node[k]
    del node[key[-1]]
    return dump(doc)


def nested(depth, flow):
    if flow:
        return "a: " + "[" * depth + "]" * depth + "\n"
    return "".join(" " * i + "a:\n" for i in range(depth)) + " " * depth + "b: 1\n"


def alias_bomb(levels=9):
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def yaml_cases(make_doc, positive_key, bounded_key):
    """(label, content) pairs; content is str (UTF-8 text), bytes, or a Path-producing callable."""
    valid = dump(make_doc())
    first_key = next(iter(make_doc()))
    cases = [
        ("nested 1000 deep (block)", nested(1000, flow=False)),      # 500 kB: refused for its size
        ("nested 300 deep (block)", nested(300, flow=False)),        # 45 kB: refused for its depth
        ("nested 1000 deep (flow)", nested(1000, flow=True)),
        ("alias bomb", alias_bomb()),
        ("one anchor and alias", valid + "extra_a: &x 1\nextra_b: *x\n"),
        ("merge key with alias", "base: &b {x: 1}\nother:\n  <<: *b\n"),
        ("nan", with_value(make_doc(), bounded_key, ".nan")),
        ("inf", with_value(make_doc(), bounded_key, ".inf")),
        ("-inf", with_value(make_doc(), bounded_key, "-.inf")),
        ("1e999 overflows to inf", with_value(make_doc(), bounded_key, "1e999")),
        ("huge number", with_value(make_doc(), bounded_key, "1.0e300")),
        ("5000-digit integer", with_value(make_doc(), bounded_key, "9" * 5000)),
        ("400-digit integer", with_value(make_doc(), bounded_key, "9" * 400)),
        ("bool for a number", with_value(make_doc(), bounded_key, "true")),
        ("string for a number", with_value(make_doc(), bounded_key, "'three'")),
        ("list for a number", with_value(make_doc(), bounded_key, "[1, 2]")),
        ("mapping for a number", with_value(make_doc(), bounded_key, "{a: 1}")),
        ("a 100 kB string for a number", with_value(make_doc(), bounded_key, "'" + "x" * 100_000 + "'")),
        ("zero where positive", with_value(make_doc(), positive_key, "0")),
        ("negative where positive", with_value(make_doc(), positive_key, "-1.5")),
        ("null where a number", with_value(make_doc(), positive_key, "null")),
        ("duplicate key", f"{first_key}: 1\n" + valid),
        ("unknown key", valid + "no_such_key: 1\n"),
        ("a 100 kB unknown key", valid + "k" * 100_000 + ": 1\n"),
        ("missing key", without(make_doc(), positive_key)),
        ("top level is a list", "- 1\n- 2\n"),
        ("top level is a string", "just some words\n"),
        ("tab indentation", valid + "nested:\n\tkey: 1\n"),
        ("unclosed bracket", valid + "broken: [1, 2\n"),
        ("binary garbage", bytes(range(256)) * 4),
        ("NUL bytes", b"a: 1\x00\x00\x00\n"),
        ("invalid UTF-8", valid.encode() + b"\xff\xfe\xfa\n"),
        ("UTF-16 with BOM", valid.encode("utf-16")),
        ("UTF-8 BOM then an unknown key", "\ufeff" + valid + "no_such_key: 1\n"),
        ("20000 values", "a: [" + "1, " * 20_000 + "]\n"),
        ("a 200 kB comment line then an unknown key", "#" + "x" * 200_000 + "\nno_such_key: 1\n"),
        ("300 kB of text", valid + "#" + "y" * 300_000 + "\n"),
        ("50 MB file", "big"),
        ("a directory", "dir"),
        ("a missing file", "missing"),
    ]
    if valid.count("\n") and make_doc() != _faults_doc():
        cases.append(("empty file", ""))
        cases.append(("only a comment", "# nothing here\n"))
    return cases


WPL_GOOD = "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t35.7058\t4.5419\t470.0\t1\n"


def wpl_line(seq=1, current=0, frame=3, command=16, p=("0", "0", "0", "nan"), x="35.7", y="4.54", z="3.0",
             auto=1):
    return "\t".join(map(str, (seq, current, frame, command, *p, x, y, z, auto))) + "\n"


def wpl_cases():
    g = WPL_GOOD
    return [
        ("nan latitude", g + wpl_line(x="nan")),
        ("inf longitude", g + wpl_line(y="inf")),
        ("-inf altitude", g + wpl_line(z="-inf")),
        ("nan altitude", g + wpl_line(z="NaN")),
        ("infinite param1", g + wpl_line(p=("inf", "0", "0", "0"))),
        ("1e400 param2", g + wpl_line(p=("0", "1e400", "0", "0"))),
        ("param beyond float32", g + wpl_line(p=("1e39", "0", "0", "0"))),
        ("z beyond float32", g + wpl_line(z="1e39")),
        ("latitude 91", g + wpl_line(x="91.0")),
        ("longitude -181", g + wpl_line(y="-181")),
        ("local x beyond int32", g + wpl_line(frame=1, x="1e6")),
        ("mission-frame x beyond int32", g + wpl_line(frame=2, command=178, x="3e9")),
        ("huge latitude", g + wpl_line(x="1e300")),
        ("frame 300", g + wpl_line(frame=300)),
        ("command 70000", g + wpl_line(command=70000)),
        ("negative seq", g + wpl_line(seq=-1)),
        ("current 2", g + wpl_line(current=2)),
        ("autocontinue 5", g + wpl_line(auto=5)),
        ("a 5000-digit seq", g + wpl_line(seq="9" * 5000)),
        ("float where an integer", g + wpl_line(command="16.5")),
        ("word for a number", g + wpl_line(x="north")),
        ("11 fields", g + "1\t0\t3\t16\t0\t0\t0\t0\t35.7\t4.54\t3.0\n"),
        ("13 fields", g + wpl_line().rstrip("\n") + "\t7\n"),
        ("wrong header", "QGC WPL 120\n" + wpl_line()),
        ("a 500 kB header", "QGC WPL" + "X" * 500_000 + "\n"),
        ("a 500 kB line", g + "1 " * 250_000 + "\n"),
        ("200000 fields on a line", g + "\t".join(["0"] * 200_000) + "\n"),
        ("binary garbage", b"QGC WPL 110\n" + bytes(range(256)) * 4),
        ("invalid UTF-8", g.encode() + b"\xff\xfe\n"),
        ("NUL bytes in a line", g + "1\t0\t3\t16\t0\x00\t0\t0\t0\t35.7\t4.54\t3.0\t1\n"),
        ("empty file", ""),
        ("only the header", "QGC WPL 110\n"),
        ("50 MB file", "big"),
        ("a directory", "dir"),
        ("a missing file", "missing"),
    ]


def scenario_specific():
    doc = _scenario_doc

    def edit(**changes):
        d = doc()
        d.update(changes)
        return dump(d)
    return [
        ("motor 7", edit(faults=[{"t_s": 1.0, "motor": 7, "loss": 0.5}])),
        ("motor 0", edit(faults=[{"t_s": 1.0, "motor": 0, "loss": 0.5}])),
        ("loss 1.5", edit(faults=[{"t_s": 1.0, "motor": 1, "loss": 1.5}])),
        ("negative fault time", edit(faults=[{"t_s": -1.0, "motor": 1, "loss": 0.5}])),
        ("fault time 1e300", edit(faults=[{"t_s": 1e300, "motor": 1, "loss": 0.5}])),
        ("run_s shorter than duration_s", edit(run_s=1.0, duration_s=10.0)),
        ("unknown controller", edit(controller="magic")),
        ("mission file missing", edit(mission="/nonexistent/m.yaml")),
        ("mission path with a NUL", edit(mission="a\x00b.yaml")),
        ("mission is a number", edit(mission=3)),
        ("inline mission with nan", edit(mission={"takeoff": {"alt_m": float("nan")}})),
        ("inline mission waypoint 1e300 m away",
         edit(mission={"takeoff": {"alt_m": 3.0}, "waypoints": [{"north_m": 1e300, "east_m": 0, "alt_m": 3}]})),
        ("seed beyond 64 bits", edit(seed=2 ** 70)),
        ("estimator not a choice", edit(estimator="kalman")),
    ]


def fault_specific(make_doc):
    return [
        ("motor 7", dump({"faults": [{"t_s": 1.0, "motor": 7, "loss": 0.5}]})),
        ("motor 0", dump({"faults": [{"t_s": 1.0, "motor": 0, "loss": 0.5}]})),
        ("motor 1.5", dump({"faults": [{"t_s": 1.0, "motor": 1.5, "loss": 0.5}]})),
        ("loss 2", dump({"faults": [{"t_s": 1.0, "motor": 1, "loss": 2.0}]})),
        ("fault time 1e300 (overflows the microsecond clock)",
         dump({"faults": [{"t_s": 1e300, "motor": 1, "loss": 0.5}]})),
        ("faults is a mapping", "faults: {t_s: 1, motor: 1, loss: 0.5}\n"),
        ("mass scale 100", dump({"plant_changes": [{"t_s": 1.0, "mass_scale": 100.0,
                                                               "inertia_scale": 1.0}]})),
    ]


def all_cases():
    out = []
    for fmt, (make_doc, _, positive, bounded) in FORMATS.items():
        out += [(fmt, label, content) for label, content in yaml_cases(make_doc, positive, bounded)]
    out += [("wpl", label, content) for label, content in wpl_cases()]
    out += [("scenario", label, content) for label, content in scenario_specific()]
    out += [("fault schedule", label, content) for label, content in fault_specific(_faults_doc)]
    out.append(("scenario", "mission file nested 1000 deep", "scenario->deep mission"))
    out.append(("scenario", "WPL mission file with nan", "scenario->nan wpl"))
    return out


def argv_for(fmt, path):
    if fmt == "wpl":
        return gcs_main, [*NO_VEHICLE, "mission", "upload", str(path)]
    return FORMATS[fmt][1](str(path))


@pytest.fixture(scope="module")
def big_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("big") / "big.yaml"
    line = b"# " + b"z" * 1021 + b"\n"
    with open(path, "wb") as f:
        f.write(WPL_GOOD.encode())
        for _ in range(50 * 1024):
            f.write(line)
    assert path.stat().st_size > 50 * 2 ** 20 > MAX_FILE_BYTES
    return path


def materialise(fmt, content, tmp_path, big_file):
    suffix = ".txt" if fmt == "wpl" else ".yaml"
    if content == "big":
        return big_file
    if content == "dir":
        d = tmp_path / ("d" + suffix)
        d.mkdir()
        return d
    if content == "missing":
        return tmp_path / ("missing" + suffix)
    if content in ("scenario->deep mission", "scenario->nan wpl"):
        mission = tmp_path / ("m.yaml" if "deep" in content else "m.txt")
        mission.write_text(nested(1000, flow=True) if "deep" in content else WPL_GOOD + wpl_line(x="nan"))
        doc = _scenario_doc()
        doc["mission"] = mission.name
        content = dump(doc)
    path = tmp_path / ("hostile" + suffix)
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    return path


CASES = all_cases()


@pytest.mark.timeout(60)
@pytest.mark.parametrize("fmt", sorted({c[0] for c in CASES}))
def test_every_hostile_file_is_one_short_line_and_exit_2(fmt, tmp_path, big_file, capsys):
    cases = [(label, content) for f, label, content in CASES if f == fmt]
    assert len(cases) >= 20
    main, argv = argv_for(fmt, tmp_path / "warm-up")
    assert main(argv) == 2            # the first call imports what the program needs: not the file's cost
    capsys.readouterr()
    problems = []
    for i, (label, content) in enumerate(cases):
        case_dir = tmp_path / str(i)
        case_dir.mkdir()
        path = materialise(fmt, content, case_dir, big_file)
        main, argv = argv_for(fmt, path)
        t0 = time.thread_time()        # CPU time: what the file costs, whatever else loads the machine
        try:
            rc = main(argv)
        except Accepted:
            rc = "accepted"
        except BaseException as exc:       # noqa: BLE001 - what escapes is what the test reports
            rc = f"raised {type(exc).__name__}"
        elapsed = time.thread_time() - t0
        out, err = capsys.readouterr()
        lines = err.strip().splitlines()
        if rc != 2 or len(lines) != 1 or len(lines[0]) > MAX_LINE_CHARS or elapsed > MAX_SECONDS \
                or "Traceback" in err:
            problems.append(f"{label}: rc {rc}, {elapsed:.2f} s, stderr {err[:300]!r}")
    assert not problems, f"{fmt}:\n" + "\n".join(problems)


def test_the_valid_base_documents_load(tmp_path, capsys):
    """The batteries are built from valid files: each loads and would start (so a refusal is the case's)."""
    for fmt, (make_doc, argv, _, _) in FORMATS.items():
        path = tmp_path / f"{fmt.replace(' ', '_')}.yaml"
        path.write_text(dump(make_doc()))
        main, args = argv(str(path))
        if fmt == "mission":       # loads, then finds no vehicle in 0.2 s: exit 1, not 2
            assert main(args) == 1, capsys.readouterr().err
            continue
        if fmt == "fault feasibility":
            assert main(args) in (0, 1), capsys.readouterr().err
            continue
        with pytest.raises(Accepted):
            main(args)
    wpl = tmp_path / "ok.txt"
    wpl.write_text(WPL_GOOD + wpl_line())
    assert gcs_main([*NO_VEHICLE, "mission", "upload", str(wpl)]) == 1
    assert "no HEARTBEAT" in capsys.readouterr().err


# ---- the issue's three, through real processes: exit code, time, memory ------------------

# ``python -m MODULE ARGS`` that also writes its peak resident memory (VmHWM) at exit.
# Measured inside: a forked child's ru_maxrss counts the parent's (pytest's) pages.
PEAK_RSS = (
    "import atexit, os, runpy, sys\n"
    "def peak():\n"
    "    with open('/proc/self/status') as f, open(os.environ['PEAK_RSS_OUT'], 'w') as out:\n"
    "        out.write(next(line for line in f if line.startswith('VmHWM')).split()[1])\n"
    "atexit.register(peak)\n"
    "sys.argv = sys.argv[1:]\n"
    "runpy.run_module(sys.argv[0], run_name='__main__', alter_sys=True)\n")

@pytest.mark.timeout(120)
def test_real_processes_exit_2_in_one_line_within_budget(tmp_path):
    deep = tmp_path / "deep.yaml"
    deep.write_text(nested(1000, flow=True))
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(alias_bomb(9))
    nan_wpl = tmp_path / "nan.txt"
    nan_wpl.write_text(WPL_GOOD + wpl_line(x="nan"))
    inf_wpl = tmp_path / "inf.txt"
    inf_wpl.write_text(WPL_GOOD + wpl_line(y="inf"))
    nan_scenario = tmp_path / "scn.yaml"
    doc = _scenario_doc()
    doc["mission"] = nan_wpl.name
    nan_scenario.write_text(dump(doc))
    big = tmp_path / "big.yaml"
    with open(big, "wb") as f:
        f.truncate(50 * 2 ** 20)
    runs = [
        (["ground.scenario_cli", "run", str(deep)], "nested deeper than 32 levels"),
        (["sim", "--faults", str(deep)], "nested deeper than 32 levels"),
        (["sim", "--faults", str(bomb)], "anchors and aliases"),
        (["ground", "mission", "upload", str(bomb)], "anchors and aliases"),
        (["ground", "mission", "upload", str(nan_wpl)], "line 3: x 'nan' is not a finite number"),
        (["ground", "mission", "upload", str(inf_wpl)], "line 3: y 'inf' is not a finite number"),
        (["ground.scenario_cli", "run", str(nan_scenario)], "x 'nan' is not a finite number"),
        (["autopilot", "--gains", str(big)], "larger than 1 MiB"),
    ]
    peak_file = tmp_path / "peak_rss_kb"
    env = {**os.environ, "PYTHONPATH": str(CONFIGS.parent), "PEAK_RSS_OUT": str(peak_file)}
    for argv, needle in runs:
        t0 = time.monotonic()
        with open(tmp_path / "stderr", "w+b") as stderr:      # a file: a huge message cannot block the pipe
            proc = subprocess.Popen([sys.executable, "-c", PEAK_RSS, *argv], cwd=tmp_path,
                                    stdout=subprocess.DEVNULL, stderr=stderr, env=env)
            _, status, usage = os.wait4(proc.pid, 0)
            proc.returncode = os.waitstatus_to_exitcode(status)
            wall_s = time.monotonic() - t0
            stderr.seek(0)
            err = stderr.read(100_000).decode(errors="replace")
        lines = err.strip().splitlines()
        assert proc.returncode == 2, (argv, err[:500])
        assert len(lines) == 1 and needle in lines[0] and len(lines[0]) <= MAX_LINE_CHARS, (argv, err[:500])
        peak_mb = int(peak_file.read_text()) / 1024
        assert peak_mb < MAX_RSS_MB, (argv, peak_mb)
        # the interpreter's start-up and imports are most of this (about 0.5 s unloaded)
        assert usage.ru_utime + usage.ru_stime < 3.0 and wall_s < 15.0, (argv, usage, wall_s)
