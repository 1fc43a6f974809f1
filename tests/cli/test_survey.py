"""`idfra survey serve|results|export` through the command line."""

from __future__ import annotations

import csv
import io
import json
import socket
import sqlite3
import subprocess
from pathlib import Path

import pytest

from tests.cli_runner import idfra
from tests.survey.helpers import Client, ServerProcess, write_pairs


@pytest.fixture
def pairs_file(tmp_path: Path) -> Path:
    return write_pairs(tmp_path / "survey")


def one_error_line(done: subprocess.CompletedProcess[str]) -> str:
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, done.stderr
    return lines[0]


def test_results_and_export_read_what_was_voted(pairs_file: Path, tmp_path: Path):
    db = tmp_path / "votes.sqlite"
    server = ServerProcess(pairs_file, db)
    try:
        client = Client(server.port)
        for _ in range(2):
            participant = client.join()
            while (answer := client.next(participant)).status == 200:
                assert client.vote(participant, answer.body["pair"], "right").status == 201
        served = client.results().body
        client.close()
    finally:
        server.kill()
    done = idfra("survey", "results", "--db", str(db), "--json", "--plot", str(tmp_path / "f.png"))
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == served
    assert served["total_votes"] == 12
    assert (tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")
    table = idfra("survey", "results", "--db", str(db))
    assert table.returncode == 0 and "overall" in table.stdout and "12 votes" in table.stdout
    exported = idfra("survey", "export", "--db", str(db), "--csv")
    assert exported.returncode == 0, exported.stderr
    rows = list(csv.DictReader(io.StringIO(exported.stdout)))
    assert len(rows) == 12 and {r["choice"] for r in rows} == {"right"}
    assert {r["method"] for r in rows} == {"idfra", "bloxnet"}


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["results", "--db", "{tmp}/absent.sqlite"], "no such survey database"),
        (["export", "--db", "{tmp}/absent.sqlite", "--csv"], "no such survey database"),
        (["serve", "{tmp}/absent.json", "--db", "{tmp}/v.sqlite"], "cannot read the pairs file"),
        (["serve", "{pairs}", "--db", "{tmp}/no/dir/v.sqlite"], "does not exist"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message, pairs_file: Path, tmp_path: Path):
    args = [a.format(tmp=tmp_path, pairs=pairs_file) for a in args]
    assert message in one_error_line(idfra("survey", *args))


def test_serving_on_a_port_in_use_is_bad_input(pairs_file: Path, tmp_path: Path):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        done = idfra("survey", "serve", str(pairs_file), "--db", str(tmp_path / "v.sqlite"),
                     "--port", str(port))  # fmt: skip
    assert "cannot listen" in one_error_line(done)


@pytest.mark.parametrize(
    ("token", "message"),
    [
        ("", "--admin-token: empty"),
        ("   ", "--admin-token: empty"),
        ("x", "1 characters; at least 16"),
        ("fifteen-chars-x", "15 characters; at least 16"),
    ],
)
def test_an_empty_or_short_admin_token_is_refused(
    token: str, message: str, pairs_file: Path, tmp_path: Path
):
    serve = ["survey", "serve", str(pairs_file), "--db", str(tmp_path / "v.sqlite"), "--port", "0"]
    assert message in one_error_line(idfra(*serve, "--admin-token", token))
    if token:  # an empty variable is no variable: a token is generated and printed
        from_env = idfra(*serve, env={"IDFRA_SURVEY_ADMIN_TOKEN": token}, timeout=30)
        assert message in one_error_line(from_env)


def test_a_generated_admin_token_is_printed_and_opens_the_results(pairs_file: Path, tmp_path: Path):
    server = ServerProcess(pairs_file, tmp_path / "v.sqlite", token=None)
    try:
        client = Client(server.port)
        said = "".join(server.said)
        while "admin token" not in said:  # printed after the address line
            line = server.proc.stderr.readline()
            assert line, said
            said += line
        token = said.split("admin token for /api/results: ", 1)[1].split()[0]
        assert len(token) == 32
        answer = client.request("GET", "/api/results", headers={"Authorization": f"Bearer {token}"})
        assert answer.status == 200 and answer.body["total_votes"] == 0
        client.close()
    finally:
        server.kill()


def test_a_sixteen_character_token_is_taken_and_not_printed(pairs_file: Path, tmp_path: Path):
    server = ServerProcess(pairs_file, tmp_path / "v.sqlite", token="sixteen-chars-ok")
    try:
        client = Client(server.port)
        headers = {"Authorization": "Bearer sixteen-chars-ok"}
        assert client.request("GET", "/api/results", headers=headers).status == 200
        client.close()
    finally:
        rest = server.kill()
    assert "sixteen-chars-ok" not in "".join(server.said) + rest


@pytest.mark.parametrize("image", ["images/a\u0000b.png", "images/\ud800.png"])
def test_a_nul_or_undecodable_image_path_exits_2_with_one_line(
    image: str, pairs_file: Path, tmp_path: Path
):
    data = json.loads(pairs_file.read_text())
    data["pairs"][0]["left"]["image"] = image
    pairs_file.write_text(json.dumps(data))
    done = idfra("survey", "serve", str(pairs_file), "--db", str(tmp_path / "v.sqlite"))
    assert "pairs.0.left.image" in one_error_line(done)


def test_identical_pairs_are_reported_and_left_out_unless_allowed(pairs_file: Path, tmp_path: Path):
    pair = json.loads(pairs_file.read_text())["pairs"][0]
    folder = pairs_file.parent
    (folder / pair["right"]["image"]).write_bytes((folder / pair["left"]["image"]).read_bytes())
    for options, served, kept in [
        ((), 5, "left out (--allow-identical serves it)"),
        (("--allow-identical",), 6, "served anyway (--allow-identical)"),
    ]:
        server = ServerProcess(pairs_file, tmp_path / f"v{served}.sqlite", *options)
        try:
            client = Client(server.port)
            assert client.request("GET", "/healthz").body == {"pairs": served}
            client.close()
        finally:
            server.kill()
        warning = [line for line in server.said if line.startswith("warning:")]
        assert warning == [
            f"warning: pair {pair['id']!r} shows the same image on both sides; {kept}\n"
        ]


def test_codes_made_while_serving_join_and_an_online_backup_holds_the_votes(
    pairs_file: Path, tmp_path: Path
):
    db = tmp_path / "votes.sqlite"
    server = ServerProcess(pairs_file, db, "--invites")
    try:
        made = idfra("survey", "invite", "--db", str(db), "--n", "2")
        assert made.returncode == 0, made.stderr
        codes = made.stdout.split()
        client = Client(server.port)
        participant = client.join(codes[0])
        pair = client.next(participant).body["pair"]
        assert client.vote(participant, pair, "left").status == 201
        served = client.results().body
        client.close()
        backup = tmp_path / "backup.sqlite"
        with sqlite3.connect(db) as source, sqlite3.connect(backup) as copy:
            source.backup(copy)  # while the server holds the database open
    finally:
        server.kill()
    assert "by invitation: 0 of 0 codes unused" in "".join(server.said)
    offline = idfra("survey", "results", "--db", str(backup), "--json")
    assert offline.returncode == 0, offline.stderr
    assert json.loads(offline.stdout) == served and served["total_votes"] == 1
