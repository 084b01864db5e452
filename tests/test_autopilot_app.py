"""autopilot/app.py's ground-link batching: telemetry waits at most GCS_HOLD_S to fill a datagram,
answers to the ground go at once."""
import pytest

from autopilot import app as app_mod
from autopilot.app import GCS_FILL, GCS_HOLD_S, AutopilotApp
from autopilot.settings import load_settings
from autopilot.vehicle import Outbox
from mqshared.udp_link import UdpLink


@pytest.fixture
def pair():
    ground = UdpLink(bind=("127.0.0.1", 0))
    hil = UdpLink(bind=("127.0.0.1", 0))
    ap = AutopilotApp(load_settings("at2fbc", "truth"), hil.local_address, ground.local_address, ("127.0.0.1", 0))
    yield ap, ground
    ap.close()
    ground.close()
    hil.close()


def received(link):
    return [data for data, _ in link.recv_datagrams(0.2)]


def test_small_frames_wait_then_go_out_together_in_order(pair):
    ap, ground = pair
    ap._flush(Outbox(gcs=[b"a" * 40]), now=100.0)
    ap._flush(Outbox(gcs=[b"b" * 40]), now=100.0 + GCS_HOLD_S / 2)
    assert received(ground) == []                          # held: under GCS_FILL, within the hold
    ap._flush(Outbox(gcs=[b"c" * 40]), now=100.0 + GCS_HOLD_S)  # the first frame's hold is over
    assert received(ground) == [b"a" * 40 + b"b" * 40 + b"c" * 40]


def test_a_full_batch_goes_out_at_once_split_at_the_datagram_limit(pair):
    ap, ground = pair
    frames = [bytes([k]) * 300 for k in range(6)]            # 1800 bytes >= GCS_FILL
    assert sum(map(len, frames[:3])) < GCS_FILL <= sum(map(len, frames[:4]))
    for f in frames[:3]:
        ap._flush(Outbox(gcs=[f]), now=5.0)
    assert received(ground) == []
    ap._flush(Outbox(gcs=frames[3:]), now=5.0)
    got = received(ground)
    assert b"".join(got) == b"".join(frames)                 # nothing lost, nothing reordered
    assert all(len(d) <= app_mod.DATAGRAM_MAX for d in got) and len(got) == 2


def test_an_answer_to_the_ground_goes_at_once_after_what_was_held(pair):
    ap, ground = pair
    ap._flush(Outbox(gcs=[b"t" * 40]), now=7.0)                      # telemetry of a HIL step: held
    ap._flush(Outbox(gcs=[]), now=7.0, hold=False)                   # nothing to answer: still held
    assert received(ground) == []
    ap._flush(Outbox(gcs=[b"r" * 30]), now=7.0, hold=False)          # e.g. a MISSION_REQUEST_INT
    assert received(ground) == [b"t" * 40 + b"r" * 30]               # in order, without the hold
