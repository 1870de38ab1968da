"""The local web page of ``mrsynth play`` and its JSON API.

The server is Python's own :class:`http.server.ThreadingHTTPServer`: the API is a handful of JSON
routes over one :class:`~mrsynth.play.session.Session`, which needs no web framework, and the
page is three static files drawing SVG, so nothing is loaded from the network.  One lock guards
the session; every request is answered in its own thread.

==========================  =============================================================
route                       answer
==========================  =============================================================
``GET /``                   the page (``/static/app.js``, ``/static/style.css``)
``GET /api/task``           the workspace, robots, goals and the player's names
``GET /api/state``          the current step (:meth:`Session.state_json`)
``GET /api/node/<id>``      a node of the controller and its successors (graph view)
``GET /api/steps``          the step list as JSON
``GET /api/events``         the step list as a sensor event file for ``mrsynth simulate``
``POST /api/step``          ``{"state": id, "move": {"robot1.glass": true}}``: play a move
``POST /api/undo``          ``{"state": id}``: take back the last step
``POST /api/restart``       ``{"state": id, "start": node}``: start again (from that node)
==========================  =============================================================

A bad request gets ``{"error": message, "status": ..., "state_id": current}`` with status 400
(malformed), 403 (a ``Host`` that is not this server's), 404 (no such route or node), 409 (a
stale state), 413 (a body over 64 KiB), 415 (a POST whose body is not ``application/json``) or
422 (an illegal move, with the lines it breaks under ``"broken"``); the server keeps running.

Only this machine's pages should drive a server on 127.0.0.1: a POST must be
``application/json``, which a page of another site cannot send without the browser asking first
(and this server never allows it), and on a loopback address the ``Host`` header must name the
loopback address and port, which turns away pages that rebind their own name to 127.0.0.1.
"""

from __future__ import annotations

import json
import logging
import re
import socket
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any, Callable

from ..errors import IllegalMoveError, MrsynthError, PlayError, StaleStateError
from ..sim.abstraction import DiscreteModel
from .events import record
from .session import Session, play_steps

log = logging.getLogger(__name__)

#: The largest request body read.
MAX_BODY = 64 * 1024
#: The page's files and their content types.
ASSETS = {"index.html": "text/html; charset=utf-8", "app.js": "text/javascript; charset=utf-8",
          "style.css": "text/css; charset=utf-8"}

_NODE = re.compile(r"^/api/node/(\d{1,12})$")


def _asset(name: str) -> bytes:
    return resources.files(__package__).joinpath("static", name).read_bytes()


class _Reply(Exception):
    """An answer other than 200, raised inside a handler."""

    def __init__(self, status: int, message: str, **extra: Any) -> None:
        super().__init__(message)
        self.status = status
        self.extra = extra


class _IPv6Server(ThreadingHTTPServer):
    address_family = socket.AF_INET6


class PlayServer:
    """The web server of one play.

    Parameters
    ----------
    session
        The play.
    host, port
        Where to listen (port 0: any free port).
    explain
        Called once, in a thread of its own, for an unrealizable task: returns the explanation
        (:func:`mrsynth.explanation.report.explain`) that the page shows beside the play.
    seed, period
        Of the simulated run that times the event file (:mod:`mrsynth.play.events`).

    Examples
    --------
    >>> server = PlayServer(session, port=0)        # doctest: +SKIP
    >>> server.start(); print(server.url)          # doctest: +SKIP
    >>> server.close()                             # doctest: +SKIP
    """

    def __init__(self, session: Session, *, host: str = "127.0.0.1", port: int = 0,
                 explain: Callable[[], Any] | None = None, seed: int = 0,
                 period: float = 0.5) -> None:
        self.session = session
        self.lock = threading.Lock()
        self.seed = seed
        self.period = period
        self.assets = {name: _asset(name) for name in ASSETS}
        server_class = _IPv6Server if ":" in host else ThreadingHTTPServer
        self.httpd = server_class((host, port), self._handler_class())
        self.httpd.daemon_threads = True
        bound, real_port = self.address
        loopback = ("127.0.0.1", "localhost", "[::1]", "::1")
        #: the Host headers accepted (None: any, when listening beyond the loopback)
        self.hosts: set[str] | None = (
            {f"{h}:{real_port}" for h in loopback} if bound in loopback or host in loopback
            else None)
        self._thread: threading.Thread | None = None
        self._explain = explain
        self._explainer: threading.Thread | None = None

    @property
    def address(self) -> tuple[str, int]:
        host, port = self.httpd.server_address[:2]
        return str(host), int(port)

    @property
    def url(self) -> str:
        host, port = self.address
        shown = f"[{host}]" if ":" in host else host
        return f"http://{shown}:{port}/"

    def start_explaining(self) -> None:
        """Compute the explanation in the background (once)."""
        if self._explain is None or self._explainer is not None:
            return

        def work() -> None:
            try:
                result = self._explain()
            except MrsynthError as err:  # shown on the page; the play goes on without it
                log.warning("no explanation: %s", err)
                with self.lock:
                    self.session.explanation_error = str(err)
                return
            with self.lock:
                self.session.explanation = result

        self._explainer = threading.Thread(target=work, name="mrsynth-play-explain",
                                           daemon=True)
        self._explainer.start()

    def wait_explained(self, timeout: float | None = None) -> None:
        """Wait for the explanation (tests, screenshots)."""
        if self._explainer is not None:
            self._explainer.join(timeout)

    def start(self) -> None:
        """Serve in a background thread."""
        self.start_explaining()
        self._thread = threading.Thread(target=self.httpd.serve_forever, name="mrsynth-play",
                                        daemon=True)
        self._thread.start()

    def serve_forever(self) -> None:
        """Serve in this thread until interrupted."""
        self.start_explaining()
        self.httpd.serve_forever()

    def close(self) -> None:
        """Stop serving and close the socket."""
        if self._thread is not None:
            self.httpd.shutdown()
            self._thread.join()
        self.httpd.server_close()

    # ------------------------------------------------------------------ routes
    def get(self, path: str) -> tuple[int, str, bytes]:
        session = self.session
        if path in ("/", "/index.html"):
            return 200, ASSETS["index.html"], self.assets["index.html"]
        if path.startswith("/static/"):
            name = path[len("/static/"):]
            if name in self.assets:
                return 200, ASSETS[name], self.assets[name]
            raise _Reply(404, f"no such file {path}")
        if path == "/api/task":
            with self.lock:
                return _json(session.task_json())
        if path == "/api/state":
            with self.lock:
                return _json(session.state_json())
        if path == "/api/steps":
            with self.lock:
                return _json({"spec": session.spec, "kind": session.controller.kind,
                              "steps": session.history_json()})
        if path == "/api/events":
            return self._events()
        match = _NODE.match(path)
        if match:
            with self.lock:
                try:
                    return _json(session.node_json(int(match.group(1))))
                except PlayError as err:
                    raise _Reply(404, str(err)) from None
        raise _Reply(404, f"no such page {path}")

    def _events(self) -> tuple[int, str, bytes]:

        with self.lock:
            session = self.session
            nodes = play_steps(session)
            spec = session.spec
        if session.counter:
            raise _Reply(409, "an unrealizable task has no strategy to replay: mrsynth simulate "
                              "--environment counterstrategy acts the counterstrategy out")
        recording = record(session.bitgame, session.controller, nodes, seed=self.seed,
                           period=self.period)
        text = recording.yaml(DiscreteModel(session.bitgame), spec=spec)
        return 200, "application/yaml; charset=utf-8", text.encode("utf-8")

    def post(self, path: str, body: Any) -> tuple[int, str, bytes]:
        if not isinstance(body, dict):
            raise _Reply(400, "the request body must be a JSON object")
        session = self.session
        with self.lock:
            try:
                if path == "/api/step":
                    if "move" not in body:
                        raise PlayError("the request has no \"move\"")
                    session.step(body["move"], body.get("state"))
                elif path == "/api/undo":
                    session.undo(body.get("state"))
                elif path == "/api/restart":
                    session.restart(body.get("state"), body.get("start"))
                else:
                    raise _Reply(404, f"no such action {path}")
            except StaleStateError as err:
                raise _Reply(409, str(err), state_id=session.state_id) from None
            except IllegalMoveError as err:
                raise _Reply(422, str(err), state_id=session.state_id,
                             broken=list(err.broken)) from None
            except PlayError as err:
                raise _Reply(400, str(err), state_id=session.state_id) from None
            return _json(session.state_json())

    def _handler_class(self) -> type[BaseHTTPRequestHandler]:
        server = self

        class Handler(BaseHTTPRequestHandler):
            server_version = "mrsynth-play"
            protocol_version = "HTTP/1.1"

            def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
                log.debug("%s %s", self.address_string(), format % args)

            def _send(self, status: int, ctype: str, data: bytes) -> None:
                self.send_response(status)
                self.send_header("Content-Type", ctype)
                self.send_header("Content-Length", str(len(data)))
                self.send_header("Cache-Control", "no-store")
                self.send_header("X-Content-Type-Options", "nosniff")
                self.end_headers()
                self.wfile.write(data)

            def _answer(self, work: Callable[[], tuple[int, str, bytes]]) -> None:
                try:
                    status, ctype, data = work()
                except _Reply as reply:
                    status, ctype, data = _json({"error": str(reply), "status": reply.status,
                                                 **reply.extra}, reply.status)
                except MrsynthError as err:  # e.g. a simulated run that fails its checks
                    log.warning("%s: %s", self.path, err)
                    status, ctype, data = _json({"error": str(err), "status": 500}, 500)
                self._send(status, ctype, data)

            def _check_host(self) -> None:
                if server.hosts is not None and self.headers.get("Host", "") not in server.hosts:
                    raise _Reply(403, "this server answers requests for "
                                      f"{server.url} only")

            def do_GET(self) -> None:  # noqa: N802
                def work():
                    self._check_host()
                    return server.get(self.path.split("?", 1)[0])

                self._answer(work)

            def do_POST(self) -> None:  # noqa: N802
                def work():
                    self._check_host()
                    ctype = self.headers.get("Content-Type", "").split(";", 1)[0].strip()
                    if ctype.lower() != "application/json":
                        self.close_connection = True
                        raise _Reply(415, "a POST body must be application/json")
                    return server.post(self.path.split("?", 1)[0], self._body())

                self._answer(work)

            def _body(self) -> Any:
                try:
                    length = int(self.headers.get("Content-Length", "0"))
                except ValueError:
                    raise _Reply(400, "a bad Content-Length") from None
                if length < 0:
                    raise _Reply(400, "a bad Content-Length")
                if length > MAX_BODY:
                    self.close_connection = True
                    raise _Reply(413, f"a request body over {MAX_BODY} bytes")
                raw = self.rfile.read(length)
                try:
                    return json.loads(raw.decode("utf-8")) if raw else None
                except (UnicodeDecodeError, json.JSONDecodeError) as err:
                    raise _Reply(400, f"the body is not JSON: {err}") from None

            def _refuse(self) -> None:
                self._answer(lambda: _json({"error": f"method {self.command} not allowed",
                                            "status": 405}, 405))

            do_PUT = do_DELETE = do_PATCH = _refuse  # noqa: N815

        return Handler


def _json(value: Any, status: int = 200) -> tuple[int, str, bytes]:
    return status, "application/json", json.dumps(value, default=str).encode("utf-8")
