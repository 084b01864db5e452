"""mq-view inside another ground program (mq-scenario run --view): the server in its own thread.

Owns: a LiveSource on ``udpout:127.0.0.1:<vehicle_port>`` (a port chosen here, for the caller
to give the vehicle as its --gcs-listen port), the aiohttp server on its own event loop in a
daemon thread on 127.0.0.1 (any free port), the printed URL, and a bounded close().

Must not: know about scenarios (the caller passes the port on).
"""
from __future__ import annotations

import asyncio
import socket
import threading

from aiohttp import web

from ground.errors import GroundError
from ground.view.server import ViewServer, new_token
from ground.view.sources import LiveSource
from mqshared.mavlink_ids import LOOPBACK

_START_TIMEOUT_S = 10.0


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((LOOPBACK, 0))
        return s.getsockname()[1]


class BackgroundView:
    def __init__(self, port: int = 0) -> None:
        self.vehicle_port = _free_udp_port()
        self.source = LiveSource(f"udpout:{LOOPBACK}:{self.vehicle_port}")
        self.server = ViewServer(self.source, new_token())
        self._loop = asyncio.new_event_loop()
        self._ready = threading.Event()
        self._error: str | None = None
        self._runner: web.AppRunner | None = None
        self._thread = threading.Thread(target=self._run, args=(port,), name="mq-view", daemon=True)
        self.source.start()
        self._thread.start()
        if not self._ready.wait(_START_TIMEOUT_S) or self._error:
            self.close()
            raise GroundError(self._error or f"mq-view did not start within {_START_TIMEOUT_S:g} s")
        self.url = f"http://{LOOPBACK}:{self.server.port}/?token={self.server.token}"

    def _run(self, port: int) -> None:
        asyncio.set_event_loop(self._loop)
        try:
            self._loop.run_until_complete(self._start(port))
        except OSError as exc:
            self._error = f"mq-view: cannot listen on {LOOPBACK}:{port}: {exc.strerror or exc}"
            self._ready.set()
            return
        self._ready.set()
        self._loop.run_forever()
        self._loop.run_until_complete(self._runner.cleanup())
        self._loop.close()

    async def _start(self, port: int) -> None:
        self._runner = web.AppRunner(self.server.app(), handle_signals=False, access_log=None)
        await self._runner.setup()
        site = web.TCPSite(self._runner, LOOPBACK, port)
        await site.start()
        self.server.port = self._runner.addresses[0][1]

    def close(self, timeout_s: float = 5.0) -> None:
        if self._loop.is_running():
            self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(timeout_s)
        self.source.stop()
