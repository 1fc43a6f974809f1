"""Running the survey app on uvicorn: in the foreground (``idfra survey serve``) or in a
background thread (``SurveyServer``, for benchmarks and tests)."""

from __future__ import annotations

import secrets
import socket
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType

import uvicorn

from idfra.errors import InputError
from idfra.survey.app import create_app
from idfra.survey.database import SurveyDatabase
from idfra.survey.pairs import load_pairs

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8000
ADMIN_TOKEN_BYTES = 24
START_TIMEOUT_S = 20.0
STOP_TIMEOUT_S = 10.0
GRACEFUL_SHUTDOWN_S = 3


def bind(host: str, port: int) -> socket.socket:
    """A listening TCP socket; a port in use or a bad host is bad input."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise InputError(f"--host {host}: cannot resolve ({exc.strerror})") from None
    family, kind, proto, _, address = infos[0]
    sock = socket.socket(family, kind, proto)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(address)
        sock.listen(1024)
    except OSError as exc:
        sock.close()
        raise InputError(f"--host {host} --port {port}: cannot listen ({exc.strerror})") from None
    sock.set_inheritable(True)
    return sock


def new_admin_token() -> str:
    return secrets.token_urlsafe(ADMIN_TOKEN_BYTES)


def _server(
    pairs_path: Path, db_path: Path, admin_token: str, swap: bool
) -> tuple[uvicorn.Server, SurveyDatabase, int]:
    pairs = load_pairs(pairs_path)
    db = SurveyDatabase(db_path)
    app = create_app(pairs, db, admin_token=admin_token, swap=swap)
    config = uvicorn.Config(
        app,
        log_level="warning",
        access_log=False,
        lifespan="on",
        timeout_graceful_shutdown=GRACEFUL_SHUTDOWN_S,
    )
    return uvicorn.Server(config), db, len(pairs.pairs)


def serve(
    pairs_path: Path,
    db_path: Path,
    *,
    host: str = DEFAULT_HOST,
    port: int = DEFAULT_PORT,
    admin_token: str | None = None,
    swap: bool = True,
    say: Callable[[str], None] = lambda line: None,
) -> None:
    """Serve until interrupted (Ctrl-C or SIGTERM)."""
    token = admin_token or new_admin_token()
    server, db, count = _server(pairs_path, db_path, token, swap)
    sock = bind(host, port)
    bound_port = sock.getsockname()[1]
    say(f"survey of {count} pairs at http://{host}:{bound_port}/ (votes in {db_path})")
    if admin_token is None:
        say(f"admin token for /api/results: {token}")
    try:
        server.run(sockets=[sock])
    finally:
        db.close()
        sock.close()


class SurveyServer:
    """The survey app on 127.0.0.1 in a background thread; a context manager."""

    def __init__(
        self, pairs_path: Path, db_path: Path, *, admin_token: str, swap: bool = True
    ) -> None:
        self.server, self.db, _ = _server(pairs_path, db_path, admin_token, swap)
        self.sock = bind(DEFAULT_HOST, 0)
        self.port = int(self.sock.getsockname()[1])
        self.url = f"http://{DEFAULT_HOST}:{self.port}"
        self._thread = threading.Thread(
            target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True
        )

    def __enter__(self) -> SurveyServer:
        self._thread.start()
        deadline = time.monotonic() + START_TIMEOUT_S
        while not self.server.started:
            if time.monotonic() > deadline or not self._thread.is_alive():
                self.stop()
                raise RuntimeError("the survey server did not start")
            time.sleep(0.01)
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        self._thread.join(STOP_TIMEOUT_S)
        self.sock.close()
        self.db.close()

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.stop()
