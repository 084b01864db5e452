"""mq-view: a live browser view of a flight, fed by MAVLink (live link or tlog replay).

frames.py (pure: messages -> JSON frames), sources.py (threads reading a link or a tlog),
server.py (aiohttp page + WebSocket, token-guarded), cli.py (the console script),
static/ (the hand-written page). Like the rest of ground/, it talks only MAVLink.
"""


def start_view(prog: str):
    """mq-view serving in this process, on a vehicle port of its own (embed.BackgroundView), its URL
    printed; ValueError (a one-line error) when the 'view' extra is not installed."""
    try:
        from ground.view.embed import BackgroundView
    except ImportError as exc:
        raise ValueError(f"--view needs the 'view' extra (pip install -e '.[view]'): {exc}") from None
    view = BackgroundView()
    print(f"{prog}: live view on {view.url} (while the run flies)", flush=True)
    return view
