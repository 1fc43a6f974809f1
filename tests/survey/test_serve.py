"""`serve` and its pieces in this process: what it says before it listens, the socket it
listens on, the admin token it takes, and how uvicorn is configured."""

from __future__ import annotations

import re
import socket
from pathlib import Path

import pytest
import uvicorn

from idfra.errors import InputError
from idfra.survey import SurveyDatabase, load_pairs, open_existing, serve
from idfra.survey.server import (
    bind,
    check_admin_token,
    is_loopback,
    new_admin_token,
    pair_warnings,
    serving_warnings,
)
from idfra.survey.settings import ServeSettings
from tests.survey.helpers import ADMIN_TOKEN
from tests.survey.test_pairs import make_identical
from tests.survey.test_writer import run_async

BEARER = {"Authorization": f"Bearer {ADMIN_TOKEN}"}


class Served:
    """Stands in for uvicorn's loop: records the sockets ``serve`` hands it, asks the app the
    ``probes`` (path, headers) while its database is open, then returns."""

    def __init__(
        self, monkeypatch: pytest.MonkeyPatch, probes: tuple[tuple[str, dict], ...] = ()
    ) -> None:
        self.sockets: list[socket.socket] = []
        self.listening: list[tuple[str, int]] = []
        self.configs: list[uvicorn.Config] = []
        self.answers: list[tuple[int, bytes]] = []
        served = self

        def run(server: uvicorn.Server, sockets: list[socket.socket]) -> None:
            served.configs.append(server.config)
            served.sockets.extend(sockets)
            served.listening.extend(s.getsockname()[:2] for s in sockets)
            for path, headers in probes:
                ask = get(server.config.app, path, headers)
                served.answers.append(run_async(lambda ask=ask: ask))

        monkeypatch.setattr(uvicorn.Server, "run", run)


async def get(app, path: str, headers: dict) -> tuple[int, bytes]:
    """One GET through the ASGI app: its status and body."""
    scope = {
        "type": "http", "method": "GET", "path": path, "raw_path": path.encode(),
        "query_string": b"", "root_path": "", "scheme": "http", "http_version": "1.1",
        "headers": [(k.lower().encode(), v.encode()) for k, v in headers.items()],
        "client": ("127.0.0.1", 1), "server": ("127.0.0.1", 80),
    }  # fmt: skip
    sent: list[dict] = []

    async def receive() -> dict:
        return {"type": "http.request", "body": b""}

    async def send(message: dict) -> None:
        sent.append(message)

    await app(scope, receive, send)
    return sent[0]["status"], b"".join(m.get("body", b"") for m in sent[1:])


def test_serve_says_where_it_listens_and_closes_its_socket_and_database(
    pairs_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    served = Served(monkeypatch)
    said: list[str] = []
    db = tmp_path / "v.sqlite"
    serve(pairs_file, db, port=0, admin_token=ADMIN_TOKEN, say=said.append)
    ((host, port),) = served.listening
    assert host == "127.0.0.1" and port > 0
    assert said == [f"survey of 6 pairs at http://127.0.0.1:{port}/ (votes in {db})"]
    assert served.sockets[0].fileno() == -1  # closed when serving ended
    config = served.configs[0]
    assert (config.log_level, config.access_log, config.lifespan) == ("warning", False, "on")
    assert (config.proxy_headers, config.server_header) == (False, False)
    assert (config.limit_concurrency, config.timeout_graceful_shutdown) == (1000, 3)
    reopened = open_existing(db)  # the pairs were registered, the file is free again
    try:
        assert len(reopened.pair_methods()) == 6
    finally:
        reopened.close()


def test_serve_prints_a_generated_token_and_counts_unused_invitations(
    pairs_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    Served(monkeypatch)
    db = tmp_path / "v.sqlite"
    made = SurveyDatabase(db)
    codes = made.add_invites(3)
    made.add_participant(codes[0])
    made.close()
    said: list[str] = []
    serve(pairs_file, db, port=0, settings=ServeSettings(invites=True), say=said.append)
    assert said[0] == "by invitation: 2 of 3 codes unused (idfra survey invite adds more)"
    assert said[1].startswith("survey of 6 pairs at http://127.0.0.1:")
    assert said[2].startswith("admin token for /api/results: ")
    assert len(said) == 3 and len(said[2].split(": ")[1]) == 32


def test_serve_warns_of_identical_pairs_and_an_open_host_before_it_listens(
    pairs_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    served = Served(monkeypatch)
    same = make_identical(pairs_file, 2)
    said: list[str] = []
    serve(pairs_file, tmp_path / "v.sqlite", host="0.0.0.0", port=0,
          admin_token=ADMIN_TOKEN, say=said.append)  # fmt: skip
    assert said[0] == (
        f"warning: pair {same!r} shows the same image on both sides; "
        "left out (--allow-identical serves it)"
    )
    assert said[1].startswith("warning: serving on 0.0.0.0 without --allowed-host")
    assert said[2].startswith("survey of 5 pairs at http://0.0.0.0:")
    assert len(said) == 3 and served.listening[0][0] == "0.0.0.0"


def test_a_token_given_to_serve_is_checked_before_anything_is_opened(
    pairs_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    served = Served(monkeypatch)
    with pytest.raises(InputError, match="15 characters; at least 16"):
        serve(pairs_file, tmp_path / "v.sqlite", port=0, admin_token="fifteen-chars-x")
    assert served.sockets == [] and not (tmp_path / "v.sqlite").exists()


def test_serve_on_a_port_in_use_is_bad_input_and_leaves_the_database_closed(
    pairs_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    Served(monkeypatch)
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(InputError, match=f"--host 127.0.0.1 --port {port}: cannot listen"):
            serve(pairs_file, tmp_path / "v.sqlite", port=port, admin_token=ADMIN_TOKEN)
    reopened = open_existing(tmp_path / "v.sqlite")
    reopened.close()


def test_bind_listens_on_the_address_and_refuses_an_unknown_host():
    sock = bind("127.0.0.1", 0)
    try:
        assert sock.getsockname()[0] == "127.0.0.1"
        assert sock.getsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR) == 1
        assert sock.getsockopt(socket.SOL_SOCKET, socket.SO_ACCEPTCONN) == 1
        assert sock.get_inheritable()
        with socket.create_connection(sock.getsockname()[:2], timeout=5):
            pass
    finally:
        sock.close()
    with pytest.raises(InputError, match=r"^--host no\.such\.host\.invalid: cannot resolve"):
        bind("no.such.host.invalid", 0)


@pytest.mark.parametrize(
    ("token", "message"),
    [
        ("", "--admin-token: empty (leave it out to have one generated)"),
        ("  \t ", "--admin-token: empty"),
        ("x", "--admin-token: 1 characters; at least 16 are needed"),
        ("fifteen-chars-x", "--admin-token: 15 characters; at least 16 are needed"),
    ],
)
def test_an_empty_or_short_admin_token_is_refused(token: str, message: str):
    with pytest.raises(InputError, match=f"^{re.escape(message)}"):
        check_admin_token(token)


def test_a_sixteen_character_token_and_a_generated_one_are_taken():
    check_admin_token("sixteen-chars-ok")
    made = {new_admin_token() for _ in range(3)}
    assert len(made) == 3 and all(len(token) == 32 for token in made)
    for token in made:
        check_admin_token(token)


@pytest.mark.parametrize(
    ("host", "loopback"),
    [("localhost", True), ("127.0.0.1", True), ("127.1.2.3", True), ("::1", True),
     ("0.0.0.0", False), ("::", False), ("survey.example", False), ("localhost2", False)],
)  # fmt: skip
def test_only_loopback_hosts_count_as_loopback(host: str, loopback: bool):
    assert is_loopback(host) is loopback


def test_proxy_headers_beyond_loopback_warn_that_clients_choose_their_address():
    settings = ServeSettings(allowed_hosts=("s.example",), proxy_headers=True)
    assert serving_warnings("0.0.0.0", settings) == [
        "warning: --proxy-headers on 0.0.0.0: a client reaching this port directly chooses "
        "its own address (listen on 127.0.0.1 behind the proxy)"
    ]
    assert serving_warnings("0.0.0.0", ServeSettings(proxy_headers=True)) == [
        "warning: serving on 0.0.0.0 without --allowed-host: any Host header is answered "
        "(name the survey's public host name)",
        "warning: --proxy-headers on 0.0.0.0: a client reaching this port directly chooses "
        "its own address (listen on 127.0.0.1 behind the proxy)",
    ]


def test_identical_pairs_are_warned_of_as_left_out_or_served(pairs_file: Path):
    first, second = make_identical(pairs_file, 0), make_identical(pairs_file, 4)
    pairs = load_pairs(pairs_file)
    assert pair_warnings(pairs, ServeSettings()) == [
        f"warning: pair {first!r} shows the same image on both sides; "
        "left out (--allow-identical serves it)",
        f"warning: pair {second!r} shows the same image on both sides; "
        "left out (--allow-identical serves it)",
    ]
    assert pair_warnings(pairs, ServeSettings(allow_identical=True)) == [
        f"warning: pair {first!r} shows the same image on both sides; "
        "served anyway (--allow-identical)",
        f"warning: pair {second!r} shows the same image on both sides; "
        "served anyway (--allow-identical)",
    ]


def test_the_app_served_takes_the_given_token_and_settings(
    pairs_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    served = Served(monkeypatch, probes=(("/api/results", BEARER), ("/", {})))
    same = make_identical(pairs_file, 1)
    said: list[str] = []
    settings = ServeSettings(invites=True, allow_identical=True)
    serve(pairs_file, tmp_path / "v.sqlite", port=0, admin_token=ADMIN_TOKEN, settings=settings,
          say=said.append)  # fmt: skip
    (results, page) = served.answers
    assert results[0] == 200 and b'"total_votes":0' in results[1]
    assert page[0] == 200 and b'<body data-invites="required">' in page[1]
    assert said[0] == (
        f"warning: pair {same!r} shows the same image on both sides; "
        "served anyway (--allow-identical)"
    )
    assert said[2].startswith("survey of 6 pairs at")  # the identical pair is served
