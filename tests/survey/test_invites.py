"""Invitation codes: `idfra survey invite` writes them, `serve --invites` takes each once."""

from __future__ import annotations

import csv
import io
import threading
from pathlib import Path

import pytest

from idfra.survey import SurveyDatabase, open_existing
from tests.cli_runner import idfra
from tests.survey.helpers import Client

RACERS = 8


def make_codes(db: Path, n: int) -> list[str]:
    done = idfra("survey", "invite", "--db", str(db), "--n", str(n), "--csv")
    assert done.returncode == 0, done.stderr
    rows = list(csv.reader(io.StringIO(done.stdout)))
    assert rows[0] == ["code"]
    return [row[0] for row in rows[1:]]


def test_invite_writes_single_use_codes_as_csv_or_lines(tmp_path: Path):
    db = tmp_path / "votes.sqlite"
    codes = make_codes(db, 100)
    assert len(codes) == len(set(codes)) == 100
    assert all(
        len(code) == 12 and code.replace("-", "").replace("_", "").isalnum() for code in codes
    )
    plain = idfra("survey", "invite", "--db", str(db), "--n", "3", "--out", str(tmp_path / "c"))
    assert plain.returncode == 0, plain.stderr
    lines = (tmp_path / "c").read_text().splitlines()
    assert len(lines) == 3 and "code" not in lines and not set(lines) & set(codes)
    database = open_existing(db)
    try:
        assert database.invite_counts() == (103, 0)
    finally:
        database.close()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--n", "0"], "--n"),
        (["--n", "100001"], "--n"),
        (["--n", "2", "--db", "{tmp}/no/such/dir/v.sqlite"], "does not exist"),
    ],
)
def test_bad_invite_requests_exit_2(tmp_path: Path, args: list[str], message: str):
    args = [a.format(tmp=tmp_path) for a in args]
    done = idfra("survey", "invite", "--db", str(tmp_path / "v.sqlite"), *args)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert message in done.stderr


@pytest.fixture
def invited(make_server):
    server = make_server(invites=True)
    codes = server.db.add_invites(3)
    client = Client(server.port)
    yield server, codes, client
    client.close()


def test_a_known_code_joins_once_and_is_then_used(invited):
    server, codes, client = invited
    first = client.request("POST", "/api/participants", {"invite": codes[0]})
    assert first.status == 201
    assert client.next(first.body["participant"]).status == 200
    again = client.request("POST", "/api/participants", {"invite": codes[0]})
    assert again.status == 409 and again.body == {
        "error": "this invitation code has already been used"
    }
    assert server.db.invite_counts() == (3, 1)


@pytest.mark.parametrize(
    ("body", "status"),
    [
        (None, 403),
        ({}, 403),
        ({"invite": None}, 403),
        ({"invite": "not-a-code-we-made"}, 403),
        ({"invite": "a b"}, 422),
        ({"invite": 7}, 422),
        ({"invite": "x" * 201}, 422),
        ({"code": "x"}, 422),
    ],
)
def test_no_code_or_an_unknown_one_is_refused(invited, body, status: int):
    server, _, client = invited
    assert client.request("POST", "/api/participants", body).status == status
    assert server.db.invite_counts() == (3, 0)
    assert server.db.conn.execute("SELECT COUNT(*) FROM participants").fetchone()[0] == 0


def test_a_code_raced_by_several_clients_joins_exactly_one(invited):
    server, codes, _ = invited
    statuses: list[int] = []
    start = threading.Barrier(RACERS)

    def race() -> None:
        client = Client(server.port)
        try:
            start.wait(timeout=10)
            statuses.append(
                client.request("POST", "/api/participants", {"invite": codes[1]}).status
            )
        finally:
            client.close()

    threads = [threading.Thread(target=race) for _ in range(RACERS)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=30)
    assert sorted(statuses) == [201] + [409] * (RACERS - 1)
    assert server.db.invite_counts() == (3, 1)


def test_without_invites_a_code_is_not_needed(server):
    client = Client(server.port)
    try:
        assert client.request("POST", "/api/participants").status == 201
        assert client.request("POST", "/api/participants", {}).status == 201
        assert client.request("POST", "/api/participants", {"invite": "anything"}).status == 201
    finally:
        client.close()


def test_the_database_spends_a_code_with_its_participant(tmp_path: Path):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    try:
        (code,) = db.add_invites(1)
        participant, _ = db.add_participant(code)
        row = db.conn.execute("SELECT participant, used_at FROM invites").fetchone()
        assert row[0] == participant and row[1] is not None
    finally:
        db.close()
