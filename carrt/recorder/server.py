"""The recorder's HTTP side: a Starlette app served by uvicorn.

Starlette and uvicorn because the recorder is a handful of JSON routes and one page: Starlette
is a small ASGI toolkit (routing, requests, responses, middleware and a test client, no ORM or
templates to carry), uvicorn the ASGI server it is documented with, and both are maintained by
the encode project and used by FastAPI, so their HTTP parsing is well trodden; aiohttp would do
as well, but its server and client come as one larger package, and its test client is
async-only where Starlette's runs in a plain pytest test. Nothing here parses HTTP by hand.

The page sends its messages over one websocket (`/api/socket`), the same messages that
`POST /api/<message>` takes, into the same `Recording.handle`: a key press is then one frame
each way on a connection already open, where a fetch is a request the browser's network
process sets up, a response and its body in turns, each a hop between the browser's processes
that waits for a core on a busy machine. The page's message is a text frame, its name, a space
and its JSON body; the answer a binary frame (`recording.as_binary`) whose head carries
`code` (200, or the 400/409/500 the HTTP route would answer, with its `error`) and
`served_ms`, the server's share, as the HTTP answer's Server-Timing header does. uvicorn runs
the websocket on wsproto (sans-I/O, on the h11 that its HTTP already runs on).

Every request carries the recording's token (`?token=`), compared in constant time; one
without it, or with another, gets a 403 before any route sees it, and so does a websocket
opened from another origin (a browser sends every page's websocket its Origin; other pages
reach a server on 127.0.0.1 too). The page is served with headers that keep it to itself (no
caching, no referrer, no framing, nothing loaded from elsewhere).
"""

from __future__ import annotations

import secrets
import socket
import sys
import time
from collections.abc import Callable
from typing import Any
from urllib.parse import urlsplit

from starlette.applications import Starlette
from starlette.background import BackgroundTask
from starlette.requests import HTTPConnection, Request
from starlette.responses import HTMLResponse, JSONResponse, PlainTextResponse, Response
from starlette.routing import Route, WebSocketRoute
from starlette.types import ASGIApp, Receive, Scope, Send
from starlette.websockets import WebSocket, WebSocketDisconnect

from carrt.recorder.page import PAGE
from carrt.recorder.recording import MAX_BODY, Recording, Refused, as_binary, as_json

HEADERS = {
    "Cache-Control": "no-store",
    "Referrer-Policy": "no-referrer",  # the token is in the URL
    "X-Content-Type-Options": "nosniff",
    "Content-Security-Policy": (
        "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
        "img-src data:; connect-src 'self'; frame-ancestors 'none'; base-uri 'none'"
    ),
}
BINARY_FRAME = (
    "a binary frame: the recorder's websocket takes text frames, a message's name, a space and "
    "its JSON body (`key {...}`)"
)
FORBIDDEN = (
    "403: this recorder's URL carries a token (?token=...): a request without it, or with "
    "another, is refused. Use the URL the recorder printed."
)


class TokenGate:
    """ASGI middleware: an HTTP request without the token gets a 403 and goes no further, and
    so does a websocket without it or from another origin (closed before it is accepted, which
    the server answers with a 403)."""

    def __init__(self, app: ASGIApp, token: str):
        self.app, self.token = app, token.encode()

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] in ("http", "websocket"):
            request = HTTPConnection(scope)
            given = request.query_params.get("token", "")
            allowed = secrets.compare_digest(given.encode(), self.token)
            if scope["type"] == "websocket":
                origin = request.headers.get("origin")
                host = request.headers.get("host")
                allowed = allowed and (origin is None or urlsplit(origin).netloc == host)
                if not allowed:
                    await send({"type": "websocket.close", "code": 1008})
                    return
            elif not allowed:
                await PlainTextResponse(FORBIDDEN, 403, headers=HEADERS)(scope, receive, send)
                return
        await self.app(scope, receive, send)


def build_app(
    recording: Recording, token: str, on_finish: Callable[[], None] | None = None
) -> Starlette:
    """The app of one recording. `on_finish` runs once the finish message's answer is sent
    (the command line stops the server there)."""

    async def page(request: Request) -> Response:
        return HTMLResponse(PAGE, headers=HEADERS)

    async def state(request: Request) -> Response:
        return JSONResponse(as_json(recording.state(full=True)), headers=HEADERS)

    def handle(name: str, body: bytes) -> tuple[int, dict[str, Any], float]:
        """(status, the state or {"error": ...}, the milliseconds it took) of one message.
        Called from the event loop without an await, so one message at a time: a message's
        journal write and step are never interleaved with another's, by HTTP or websocket."""
        began = time.perf_counter()
        try:
            status, answer = 200, recording.handle(name, body)
        except Refused as e:
            status, answer = e.status, {"error": e.message}
        except Exception as e:  # a failed save: the journal keeps every step
            status, answer = (
                500,
                {
                    "error": f"{type(e).__name__}: {e}. Nothing is lost: every step is in "
                    f"{recording.journal.path}; `python -m carrt.record --finish "
                    f"{recording.journal.path}` tries again"
                },
            )
        return status, answer, (time.perf_counter() - began) * 1000

    async def message(request: Request) -> Response:
        name = request.path_params["message"]
        status, answer, took = handle(name, await request.body())
        if status != 200:
            return JSONResponse(answer, status, headers=HEADERS)
        then = BackgroundTask(on_finish) if name == "finish" and on_finish else None
        # the server's share of a key press's latency (the browser's devtools show it)
        headers = {**HEADERS, "Server-Timing": f"handle;dur={took:.1f}"}
        return JSONResponse(as_json(answer), headers=headers, background=then)

    async def websocket(ws: WebSocket) -> None:
        await ws.accept()
        try:
            while True:
                frame = await ws.receive()
                if frame["type"] == "websocket.disconnect":
                    return
                text = frame.get("text")
                name, _, body = (text or "").partition(" ")
                if text is None:
                    status, answer, took = 400, {"error": BINARY_FRAME}, 0.0
                else:
                    status, answer, took = handle(name, body.encode())
                head = {"code": status, "served_ms": round(took, 2)}
                if status == 200:
                    await ws.send_bytes(as_binary(head, answer))
                    if name == "finish" and on_finish:
                        on_finish()
                else:
                    await ws.send_bytes(as_binary({**head, **answer}))
        except WebSocketDisconnect:
            return

    routes = [
        Route("/", page, methods=["GET"]),
        Route("/api/state", state, methods=["GET"]),
        WebSocketRoute("/api/socket", websocket),
        Route("/api/{message}", message, methods=["POST"]),
    ]
    app = Starlette(routes=routes)
    app.add_middleware(TokenGate, token=token)
    return app


def bind(host: str, port: int) -> socket.socket:
    """A listening socket on (host, port); port 0 takes a free one, which the socket names."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, port))
    sock.listen(16)
    sock.set_inheritable(True)
    return sock


def url(host: str, port: int, token: str) -> str:
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/?token={token}"


def serve(recording: Recording, sock: socket.socket, token: str) -> None:
    """Serve until the recording is finished, or until Ctrl-C / SIGTERM."""
    import uvicorn

    server: uvicorn.Server

    def stop() -> None:
        server.should_exit = True

    app = build_app(recording, token, on_finish=stop)
    config = uvicorn.Config(
        app,
        log_level="warning",
        access_log=False,
        lifespan="off",
        ws="wsproto",
        # a message larger than this is refused before it is read whole (the message's own
        # limit names its size)
        ws_max_size=4 * MAX_BODY,
    )
    server = uvicorn.Server(config)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
        sys.stdout.flush()
