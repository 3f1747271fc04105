"""The play page's web server: the standard library's threading HTTP server on loopback.

``GET /`` is the page (one static file, `static/play.html`, no build step, nothing from
elsewhere); ``GET /state`` the session's state as JSON; ``POST /act`` with
``{"action": ..., "t": ...}`` runs one step; ``POST /next`` starts the next episode. A
refused action answers 400 with ``{"error": message}``. One lock keeps the session to one
request at a time, whatever the browser opens.
"""

from __future__ import annotations

import errno
import json
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any

from atepomdp.errors import AtepomdpError, PlayError
from atepomdp.play.session import PlaySession

#: the largest request body read (an action is a few dozen bytes)
MAX_BODY = 4096


def page() -> bytes:
    """The play page as shipped with the package."""
    return resources.files("atepomdp.play").joinpath("static/play.html").read_bytes()


class PlayServer(ThreadingHTTPServer):
    """An HTTP server holding one play session."""

    daemon_threads = True

    def __init__(self, session: PlaySession, host: str = "127.0.0.1", port: int = 0) -> None:
        self.session = session
        self.lock = threading.Lock()
        self.failures: list[str] = []  # errors the page was answered with (500)
        self.page = page()
        try:
            super().__init__((host, port), _Handler)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise PlayError(
                    f"port {port} on {host} is in use: choose another with --port "
                    "(0 picks a free one)"
                ) from None
            raise PlayError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None

    @property
    def url(self) -> str:
        """The page's address."""
        host, port = self.server_address[:2]
        return f"http://{host!s}:{port}/"


class _Handler(BaseHTTPRequestHandler):
    """The page, the state, and the two actions."""

    server: PlayServer

    def log_message(self, format: str, *args: Any) -> None:
        """Quiet: the terminal shows the study's progress, not every request."""

    def do_GET(self) -> None:
        """The page or the state."""
        if self.path in ("/", "/index.html"):
            self._send(HTTPStatus.OK, self.server.page, "text/html; charset=utf-8")
        elif self.path == "/state":
            with self.server.lock:
                self._json(HTTPStatus.OK, self.server.session.state())
        else:
            self._json(HTTPStatus.NOT_FOUND, {"error": f"no page {self.path}"})

    def do_POST(self) -> None:
        """One step (``/act``) or the next episode (``/next``)."""
        if self.path not in ("/act", "/next"):
            self._json(HTTPStatus.NOT_FOUND, {"error": f"no action {self.path}"})
            return
        try:
            body = self._body()
            with self.server.lock:
                session = self.server.session
                if self.path == "/act":
                    action = body.get("action")
                    t = body.get("t")
                    if not isinstance(action, str) or not (t is None or isinstance(t, int)):
                        raise PlayError('an action is {"action": "up", "t": 3}')
                    session.act(action, t)
                else:
                    session.next_episode()
                state = session.state()
        except PlayError as exc:
            self._json(HTTPStatus.BAD_REQUEST, {"error": str(exc)})
            return
        except AtepomdpError as exc:  # the recording could not be written, a model failed
            self._json(HTTPStatus.INTERNAL_SERVER_ERROR, {"error": str(exc)})
            self.server.failures.append(str(exc))
            return
        self._json(HTTPStatus.OK, state)

    def _body(self) -> dict[str, Any]:
        """The request's JSON object."""
        length = int(self.headers.get("Content-Length") or 0)
        if length > MAX_BODY:
            raise PlayError(f"a request body is at most {MAX_BODY} bytes")
        try:
            body = json.loads(self.rfile.read(length) or b"{}")
        except json.JSONDecodeError:
            raise PlayError("the request body is not JSON") from None
        if not isinstance(body, dict):
            raise PlayError("the request body is not a JSON object")
        return body

    def _json(self, status: HTTPStatus, data: Any) -> None:
        """Answer with JSON."""
        self._send(status, json.dumps(data).encode("utf-8"), "application/json")

    def _send(self, status: HTTPStatus, data: bytes, kind: str) -> None:
        """Answer with ``data``, never cached."""
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(data)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(data)
