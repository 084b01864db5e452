"""mq-view: a live browser view of a flight, fed by MAVLink (live link or tlog replay).

frames.py (pure: messages -> JSON frames), sources.py (threads reading a link or a tlog),
server.py (aiohttp page + WebSocket, token-guarded), cli.py (the console script),
static/ (the hand-written page). Like the rest of ground/, it talks only MAVLink.
"""
