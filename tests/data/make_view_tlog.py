"""Make tests/data/task1_view.tlog (the browser tests' replay) from a real Task 1 flight.

  mq-scenario run configs/scenarios/task1_rigid_ekf.yaml --out runs/view --no-figures
  python tests/data/make_view_tlog.py runs/view/flight.tlog tests/data/task1_view.tlog

Keeps every record of the flight, byte for byte, except the kinds mq-view does not read
(DROP), so that the file stays well under 1 MB.
"""
import sys

from ground.tlog import TlogReader, TlogWriter
from mqshared.param_protocol import decode_param_id

DROP = {"NAMED_VALUE_FLOAT", "GLOBAL_POSITION_INT", "GPS_RAW_INT", "BATTERY_STATUS", "SYS_STATUS"}


def main(src: str, dst: str) -> None:
    kept = 0
    with TlogWriter(dst) as out:
        for stamp, msg in TlogReader(src):
            if msg.get_type() == "NAMED_VALUE_FLOAT" and decode_param_id(msg.name).startswith("MOT"):
                pass                              # rotor-effectiveness estimates, when present, are kept
            elif msg.get_type() in DROP:
                continue
            out.write(msg.get_msgbuf(), stamp)
            kept += 1
    print(f"{dst}: {kept} records")


if __name__ == "__main__":
    main(*sys.argv[1:3])
