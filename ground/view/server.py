"""mq-view's web server: one page and one WebSocket on 127.0.0.1, guarded by a per-start token.

Owns: the aiohttp application - GET / (the page), GET /static/NAME (its script and style,
package data in ground/view/static/), GET /ws (frames out; control requests in when the
server was started with control on) - and the frame pump: every 1/rate_hz wall seconds one
frame from the Source goes to every connected page as JSON. A page that connects gets a
"hello" first: the frame version, whether control is on, the recent path of this flight
(HISTORY_HZ rows) and the STATUSTEXTs kept so far, so a reconnect loses no picture. A replay starts when the first page connects.

Security (DESIGN: a page that can command the vehicle needs a token): every request must carry
``?token=<token>`` (compared in constant time) and a Host of 127.0.0.1/localhost on our port,
else 403; the WebSocket's Origin, when the browser sends one, must be this server's own.

Must not: decode MAVLink (frames.py) or read the link (sources.py).
"""
from __future__ import annotations

import asyncio
import collections
import json
import secrets
from importlib import resources

from aiohttp import WSCloseCode, WSMsgType, web

from ground.view.frames import FRAME_VERSION
from ground.view.sources import Source

DEFAULT_RATE_HZ = 20.0
HISTORY_HZ = 5.0
HISTORY_ROWS = 6000                 # 20 min of path at HISTORY_HZ
_STATIC = {"app.js": "application/javascript", "style.css": "text/css"}
_LOCAL_HOSTS = ("127.0.0.1", "localhost")


def new_token() -> str:
    return secrets.token_urlsafe(24)


def _read_static(name: str) -> str:
    return resources.files("ground.view").joinpath("static", name).read_text(encoding="utf-8")


def history_row(frame: dict) -> list:
    """What the page's plots keep of a frame: [t, est, ref, truth, att, att_sp] (None where unknown)."""
    return [frame["t"], frame["est"], frame["ref"], frame["truth"], frame["att"], frame["att_sp"]]


class ViewServer:
    def __init__(self, source: Source, token: str, control: bool = False, rate_hz: float = DEFAULT_RATE_HZ):
        self.source = source
        self.token = token
        self.control = control
        self.rate_hz = rate_hz
        self.port: int | None = None          # set once bound (the Host check needs it)
        self.clients: set[web.WebSocketResponse] = set()
        self.history: collections.deque = collections.deque(maxlen=HISTORY_ROWS)
        self.texts: list = []
        self.frames_sent = 0
        self._flight: int | None = None
        self._last_text_id = 0
        self._next_history_t: float | None = None
        self._pump: asyncio.Task | None = None
        self._page = _read_static("index.html")

    # ---- the application ------------------------------------------------------------
    def app(self) -> web.Application:
        app = web.Application(middlewares=[self._guard])
        app.router.add_get("/", self._index)
        app.router.add_get("/static/{name}", self._static)
        app.router.add_get("/ws", self._ws)
        app.on_startup.append(self._on_startup)
        app.on_shutdown.append(self._on_shutdown)
        return app

    def _host_ok(self, host: str | None) -> bool:
        if self.port is None:                 # not bound through run(): a test client, host unknown
            return True
        return host in {f"{h}:{self.port}" for h in _LOCAL_HOSTS}

    @web.middleware
    async def _guard(self, request: web.Request, handler):
        given = request.query.get("token", "")
        if not secrets.compare_digest(given.encode(), self.token.encode()):
            return web.Response(status=403, text="403: missing or wrong token (use the URL mq-view printed)\n")
        if not self._host_ok(request.headers.get("Host")):
            return web.Response(status=403, text="403: unexpected Host header\n")
        return await handler(request)

    async def _index(self, request: web.Request) -> web.Response:
        page = self._page.replace("{{TOKEN}}", self.token)
        return web.Response(text=page, content_type="text/html",
                            headers={"Cache-Control": "no-store", "Referrer-Policy": "no-referrer"})

    async def _static(self, request: web.Request) -> web.Response:
        name = request.match_info["name"]
        if name not in _STATIC:
            raise web.HTTPNotFound()
        return web.Response(text=_read_static(name), content_type=_STATIC[name],
                            headers={"Cache-Control": "no-store"})

    def origin_ok(self, origin: str | None, host: str | None) -> bool:
        """No Origin: not a browser (it needs the token all the same). Else it must be our own page's."""
        if origin is None:
            return True
        if self.port is not None:
            return origin in {f"http://{h}:{self.port}" for h in _LOCAL_HOSTS}
        return host is not None and origin == f"http://{host}"

    async def _ws(self, request: web.Request) -> web.StreamResponse:
        if not self.origin_ok(request.headers.get("Origin"), request.headers.get("Host")):
            return web.Response(status=403, text="403: cross-origin WebSocket refused\n")
        ws = web.WebSocketResponse(heartbeat=10.0)
        await ws.prepare(request)
        await ws.send_str(json.dumps({"v": FRAME_VERSION, "type": "hello", "control": self.control,
                                      "source": self.source.kind, "rate_hz": self.rate_hz,
                                      "flight": self._flight, "history": list(self.history),
                                      "texts": self.texts}))
        self.clients.add(ws)
        self.source.begin()
        try:
            async for msg in ws:
                if msg.type == WSMsgType.TEXT:
                    await self._on_request(ws, msg.data)
        finally:
            self.clients.discard(ws)
        return ws

    async def _on_request(self, ws: web.WebSocketResponse, data: str) -> None:
        try:
            request = json.loads(data)
            if not isinstance(request, dict):
                raise ValueError("not an object")
        except ValueError:
            await ws.send_str(json.dumps({"type": "ack", "cmd": None, "ok": False, "text": "bad request"}))
            return
        submit = getattr(self.source, "submit", None)
        if not self.control or submit is None:
            why = "control is off (start mq-view with --control)" if not self.control else "replay: nothing to command"
            await ws.send_str(json.dumps({"type": "ack", "cmd": request.get("cmd"), "ok": False, "text": why}))
            return
        loop = asyncio.get_running_loop()

        def reply(result: dict) -> None:        # called in the reading thread
            loop.call_soon_threadsafe(lambda: asyncio.ensure_future(self._send_ack(ws, result)))

        submit(request, reply)

    async def _send_ack(self, ws: web.WebSocketResponse, result: dict) -> None:
        if not ws.closed:
            await ws.send_str(json.dumps(result))

    # ---- the frame pump -------------------------------------------------------------
    def next_frame(self) -> dict:
        """The next frame, noting what a page that connects later needs (history, texts)."""
        frame = self.source.frame(self._last_text_id)
        if frame["flight"] != self._flight:
            self._flight = frame["flight"]
            self._last_text_id = 0              # a new flight numbers its texts from 1
            self.history.clear()
            self.texts = []
            self._next_history_t = None
            frame = self.source.frame(0)        # a new flight: all of its texts
        if frame["texts"]:
            self._last_text_id = frame["texts"][-1][0]
            self.texts = (self.texts + frame["texts"])[-200:]
        t = frame["t"]
        if t is not None and (self._next_history_t is None or t >= self._next_history_t):
            self.history.append(history_row(frame))
            self._next_history_t = t + 1.0 / HISTORY_HZ
        return frame

    async def _run_pump(self) -> None:
        loop = asyncio.get_running_loop()
        period = 1.0 / self.rate_hz
        next_at = loop.time()
        while True:
            frame = self.next_frame()
            if self.clients:
                text = json.dumps(frame, separators=(",", ":"))
                await asyncio.gather(*(ws.send_str(text) for ws in list(self.clients) if not ws.closed),
                                     return_exceptions=True)
                self.frames_sent += 1
            next_at += period
            await asyncio.sleep(max(0.0, next_at - loop.time()))

    async def _on_startup(self, app) -> None:
        self._pump = asyncio.create_task(self._run_pump())

    async def _on_shutdown(self, app) -> None:
        """Before aiohttp waits for open requests: stop the pump and close every page's WebSocket."""
        if self._pump is not None:
            self._pump.cancel()
        for ws in list(self.clients):
            await ws.close(code=WSCloseCode.GOING_AWAY, message=b"mq-view is stopping")
