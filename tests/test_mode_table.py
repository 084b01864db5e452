"""The one flight-mode table (mqshared/flight_modes.py): every consumer agrees with it, and a row
added to a test-only copy of it shows up in each of them."""
import dataclasses
import json
import os
import subprocess
import sys

import pytest

from autopilot.commander import Commander, Outcome
from autopilot.link import modes as link_modes
from autopilot.navigation import FlightParams
from autopilot.topics import FlightMode
from ground import cli, modes as ground_modes
from mqshared import flight_modes as fm
from mqshared.mavlink_ids import mavlink
from test_commander_arming import HOVER_N, MISSION, ORIGIN, estimate


def ready() -> Commander:
    c = Commander(FlightParams(), ORIGIN, HOVER_N)
    c.set_hil_connected(True)
    c.update(1.0, estimate(), 0.0, 100.0)
    return c


def test_flight_mode_is_the_table():
    assert [m.name for m in FlightMode] == [row.name for row in fm.MODES]


def test_link_encodings_are_the_table():
    assert [e.name for e in link_modes.MODES] == [row.name for row in fm.MODES]
    for row in fm.MODES:
        mode = FlightMode[row.name]
        assert link_modes.custom_mode(mode) == (row.px4_main << 16) | (row.px4_sub << 24)
        assert link_modes.mode_from_custom_mode(row.custom_mode) is mode
        if row.standard is not None:
            std = getattr(mavlink, "MAV_STANDARD_MODE_" + row.standard)
            assert link_modes.decode_standard_mode(float(std)).mode is mode
        assert link_modes.decode_set_mode(float(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED),
                                          row.px4_main, row.px4_sub).mode is mode
    listed = link_modes.available_modes_messages(0)
    assert [m.mode_name for m in listed] == [row.name for row in fm.MODES]
    assert [m.properties for m in listed] == [
        0 if row.gcs_selectable else mavlink.MAV_MODE_PROPERTY_NOT_USER_SELECTABLE for row in fm.MODES]


def test_ground_names_and_choices_are_the_table(monkeypatch):
    for row in fm.MODES:
        assert ground_modes.name(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, row.custom_mode) == row.name
    assert ground_modes.SETTABLE == {r.name: (r.px4_main, r.px4_sub) for r in fm.MODES if r.gcs_selectable}
    monkeypatch.setenv("COLUMNS", "200")
    names = ", ".join(fm.selectable_names(fm.MODES))
    assert "set a mode: " + names + "\n" in cli.build_parser().format_help()


@pytest.mark.parametrize("row", fm.MODES, ids=lambda r: r.name)
def test_commander_arming_and_entry_rules_are_the_table(row):
    c = ready()
    mode = FlightMode[row.name]
    entered = c.set_mode(mode)
    if not row.gcs_selectable:
        assert "not selectable" in entered.reason and c.mode is FlightMode.HOLD
        return
    assert entered.ok is (row.gcs_selectable and not row.needs_mission), entered
    if not entered.ok:
        assert c.set_mission(MISSION).ok and c.set_mode(mode).ok
    assert c.arm().ok is row.armable
    if not row.armable:
        assert c.arm().outcome is Outcome.DENIED and row.name in c.arm().reason
    c2 = ready()
    assert c2.arm().ok and c2.set_mission(MISSION).ok
    on_ground = c2.set_mode(mode)
    assert on_ground.ok is not row.airborne_only, on_ground


def test_the_table_refuses_duplicates():
    twin = dataclasses.replace(fm.MODES[0], name="TWIN")
    with pytest.raises(ValueError, match="PX4 mode appears twice"):
        fm.check_table(fm.MODES + (twin,))


# A copy of the table with two rows more: CIRCLE (selectable) and INTERNAL (entered by the autopilot
# only). Patched before anything reads the table, in a fresh interpreter.
_PROBE = """
import dataclasses, json
import mqshared.flight_modes as fm
hold = fm.MODES[0]
fm.MODES = fm.check_table(fm.MODES + (
    dataclasses.replace(hold, name="CIRCLE", px4_sub=201, standard=None, summary="circle"),
    dataclasses.replace(hold, name="INTERNAL", px4_sub=200, standard=None, summary="internal",
                        gcs_selectable=False, armable=False)))
from autopilot.commander import Commander
from autopilot.link import modes as link
from autopilot.navigation import FlightParams
from autopilot.topics import FlightMode
from ground import cli, modes as ground
from mqshared.geo import GeoOrigin
from mqshared.mavlink_ids import mavlink
out = {"members": [m.name for m in FlightMode],
       "available": [(m.mode_name, m.properties) for m in link.available_modes_messages(0)],
       "decoded": link.decode_set_mode(1.0, 4, 200).mode.name,
       "ground_name": ground.name(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, (4 << 16) | (200 << 24)),
       "settable": list(ground.SETTABLE)}
c = Commander(FlightParams(), GeoOrigin(47.0, 8.0, 400.0), 24.0)
out["set_internal"] = c.set_mode(FlightMode.INTERNAL).reason
out["set_circle"] = c.set_mode(FlightMode.CIRCLE).ok
out["help"] = cli.build_parser().format_help()
print(json.dumps(out))
"""


def test_a_row_added_to_a_copy_of_the_table_shows_up_everywhere():
    env = dict(os.environ, COLUMNS="200")
    run = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=60, env=env)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    base = [row.name for row in fm.MODES]
    assert out["members"] == base + ["CIRCLE", "INTERNAL"]
    assert out["available"][-2:] == [["CIRCLE", 0], ["INTERNAL", mavlink.MAV_MODE_PROPERTY_NOT_USER_SELECTABLE]]
    assert out["decoded"] == "INTERNAL" and out["ground_name"] == "INTERNAL"
    assert out["settable"] == list(fm.selectable_names(fm.MODES)) + ["CIRCLE"]
    assert "not selectable" in out["set_internal"] and out["set_circle"] is True
    assert "set a mode: " + ", ".join(fm.selectable_names(fm.MODES) + ("CIRCLE",)) + "\n" in out["help"]
