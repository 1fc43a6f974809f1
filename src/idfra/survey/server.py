"""Running the survey app on uvicorn: in the foreground (``idfra survey serve``) or in a
background thread (``SurveyServer``, for benchmarks and tests)."""

from __future__ import annotations

import ipaddress
import secrets
import socket
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType

import uvicorn

from idfra.config import (
    SURVEY_ADMIN_TOKEN_BYTES,
    SURVEY_MAX_CONNECTIONS,
    SURVEY_MIN_ADMIN_TOKEN_CHARS,
)
from idfra.errors import InputError
from idfra.survey.app import create_app
from idfra.survey.database import SurveyDatabase
from idfra.survey.pairs import PairSet, load_pairs
from idfra.survey.settings import ServeSettings

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8000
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
    return secrets.token_urlsafe(SURVEY_ADMIN_TOKEN_BYTES)


def check_admin_token(token: str) -> None:
    """A token given by the operator must be long enough not to be guessed."""
    if not token.strip():
        raise InputError("--admin-token: empty (leave it out to have one generated)")
    if len(token) < SURVEY_MIN_ADMIN_TOKEN_CHARS:
        raise InputError(
            f"--admin-token: {len(token)} characters; at least "
            f"{SURVEY_MIN_ADMIN_TOKEN_CHARS} are needed (leave it out to have one generated)"
        )


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def serving_warnings(host: str, settings: ServeSettings) -> list[str]:
    """What an operator should hear before the survey is reachable from elsewhere."""
    if is_loopback(host):
        return []
    found = []
    if not settings.allowed_hosts:
        found.append(
            f"warning: serving on {host} without --allowed-host: any Host header is answered "
            "(name the survey's public host name)"
        )
    if settings.proxy_headers:
        found.append(
            f"warning: --proxy-headers on {host}: a client reaching this port directly chooses "
            "its own address (listen on 127.0.0.1 behind the proxy)"
        )
    return found


def pair_warnings(pairs: PairSet, settings: ServeSettings) -> list[str]:
    kept = (
        "served anyway (--allow-identical)"
        if settings.allow_identical
        else "left out (--allow-identical serves it)"
    )
    return [
        f"warning: pair {pair_id!r} shows the same image on both sides; {kept}"
        for pair_id in pairs.identical
    ]


def _server(
    pairs_path: Path, db_path: Path, admin_token: str, settings: ServeSettings
) -> tuple[uvicorn.Server, SurveyDatabase, PairSet]:
    pairs = load_pairs(pairs_path, allow_identical=settings.allow_identical)
    db = SurveyDatabase(db_path)
    try:
        app = create_app(pairs, db, admin_token=admin_token, settings=settings)
    except BaseException:
        db.close()
        raise
    config = uvicorn.Config(
        app,
        log_level="warning",
        access_log=False,
        lifespan="on",
        proxy_headers=False,  # X-Forwarded-For is read by the app, and only when told to
        server_header=False,
        limit_concurrency=SURVEY_MAX_CONNECTIONS,
        timeout_graceful_shutdown=GRACEFUL_SHUTDOWN_S,
    )
    return uvicorn.Server(config), db, pairs


def serve(
    pairs_path: Path,
    db_path: Path,
    *,
    host: str = DEFAULT_HOST,
    port: int = DEFAULT_PORT,
    admin_token: str | None = None,
    settings: ServeSettings | None = None,
    say: Callable[[str], None] = lambda line: None,
) -> None:
    """Serve until interrupted (Ctrl-C or SIGTERM)."""
    settings = settings or ServeSettings()
    if admin_token is not None:
        check_admin_token(admin_token)
    token = new_admin_token() if admin_token is None else admin_token
    server, db, pairs = _server(pairs_path, db_path, token, settings)
    try:
        sock = bind(host, port)
    except BaseException:
        db.close()
        raise
    bound_port = sock.getsockname()[1]
    for line in pair_warnings(pairs, settings) + serving_warnings(host, settings):
        say(line)
    if settings.invites:
        made, used = db.invite_counts()
        say(f"by invitation: {made - used} of {made} codes unused (idfra survey invite adds more)")
    say(f"survey of {len(pairs.pairs)} pairs at http://{host}:{bound_port}/ (votes in {db_path})")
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
        self,
        pairs_path: Path,
        db_path: Path,
        *,
        admin_token: str,
        settings: ServeSettings | None = None,
    ) -> None:
        self.server, self.db, self.pairs = _server(
            pairs_path, db_path, admin_token, settings or ServeSettings()
        )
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
