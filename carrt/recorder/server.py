"""The recorder's HTTP side: a Starlette app served by uvicorn.

Starlette and uvicorn because the recorder is a handful of JSON routes and one page: Starlette
is a small ASGI toolkit (routing, requests, responses, middleware and a test client, no ORM or
templates to carry), uvicorn the ASGI server it is documented with, and both are maintained by
the encode project and used by FastAPI, so their HTTP parsing is well trodden; aiohttp would do
as well, but its server and client come as one larger package, and its test client is
async-only where Starlette's runs in a plain pytest test. Nothing here parses HTTP by hand.

Every request carries the recording's token (`?token=`), compared in constant time; one
without it, or with another, gets a 403 before any route sees it. The page is served with
headers that keep it to itself (no caching, no referrer, no framing, nothing loaded from
elsewhere).
"""

from __future__ import annotations

import secrets
import socket
import sys
import time
from collections.abc import Callable

from starlette.applications import Starlette
from starlette.background import BackgroundTask
from starlette.requests import Request
from starlette.responses import HTMLResponse, JSONResponse, PlainTextResponse, Response
from starlette.routing import Route
from starlette.types import ASGIApp, Receive, Scope, Send

from carrt.recorder.page import PAGE
from carrt.recorder.recording import Recording, Refused

HEADERS = {
    "Cache-Control": "no-store",
    "Referrer-Policy": "no-referrer",  # the token is in the URL
    "X-Content-Type-Options": "nosniff",
    "Content-Security-Policy": (
        "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
        "img-src data:; connect-src 'self'; frame-ancestors 'none'; base-uri 'none'"
    ),
}
FORBIDDEN = (
    "403: this recorder's URL carries a token (?token=...): a request without it, or with "
    "another, is refused. Use the URL the recorder printed."
)


class TokenGate:
    """ASGI middleware: an HTTP request without the token gets a 403 and goes no further."""

    def __init__(self, app: ASGIApp, token: str):
        self.app, self.token = app, token.encode()

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            given = Request(scope).query_params.get("token", "")
            if not secrets.compare_digest(given.encode(), self.token):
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
        return JSONResponse(recording.state(full=True), headers=HEADERS)

    async def message(request: Request) -> Response:
        name = request.path_params["message"]
        body = await request.body()
        # handled in the event loop, one at a time: a message's journal write and step are
        # never interleaved with another's
        began = time.perf_counter()
        try:
            answer = recording.handle(name, body)
        except Refused as e:
            return JSONResponse({"error": e.message}, e.status, headers=HEADERS)
        except Exception as e:  # a failed save: the journal keeps every step
            return JSONResponse(
                {
                    "error": f"{type(e).__name__}: {e}. Nothing is lost: every step is in "
                    f"{recording.journal.path}; `python -m carrt.record --finish "
                    f"{recording.journal.path}` tries again"
                },
                500,
                headers=HEADERS,
            )
        then = BackgroundTask(on_finish) if name == "finish" and on_finish else None
        # the server's share of a key press's latency (the browser's devtools show it)
        took = f"handle;dur={(time.perf_counter() - began) * 1000:.1f}"
        headers = {**HEADERS, "Server-Timing": took}
        return JSONResponse(answer, headers=headers, background=then)

    routes = [
        Route("/", page, methods=["GET"]),
        Route("/api/state", state, methods=["GET"]),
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
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off")
    server = uvicorn.Server(config)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
        sys.stdout.flush()
