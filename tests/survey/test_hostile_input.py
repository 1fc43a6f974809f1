"""Whatever a client sends, the answer is 4xx, never 500: bad Unicode, deep JSON, wrong
content types, huge numbers; nothing of it reaches the log as a traceback. And a property
over request bodies: no answer is 5xx and no acknowledged vote is lost or doubled."""

from __future__ import annotations

import http.client
import json
import os
import socket
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from idfra.config import SURVEY_MAX_BODY_BYTES
from tests.fuzz.strategies import EXAMPLES_ENV, FUZZ
from tests.survey.helpers import Client, ServerProcess, write_pairs

VOTE = '{"participant": %s, "pair": "giraffe-0", "choice": "left"}'
DEEP = 2000
HTTP_EXAMPLES = 150  # each is a request over HTTP; benchmarks/fuzz.py's variable sets more
JSON = "application/json"

HOSTILE_VOTES: list[tuple[str | None, bytes]] = [
    (JSON, (VOTE % '"\\ud800"').encode()),  # a lone surrogate as the participant id
    (JSON, b'{"participant": "P", "pair": "\\udfff", "choice": "left"}'),
    (JSON, b'{"participant": "P", "pair": "giraffe-0", "choice": "\\ud800"}'),
    (JSON, b"[" * DEEP + b"]" * DEEP),  # nested 2,000 deep
    (JSON, b'{"participant": ' + b"[" * DEEP + b"]" * DEEP + b"}"),
    (JSON, (VOTE % ("9" * 4000)).encode()),  # a huge number
    (JSON, (VOTE % "1e999999").encode()),
    (JSON, (VOTE % "-1e999999").encode()),
    (JSON, (VOTE % "NaN").encode()),
    (JSON, (VOTE % '"\\u0000"').encode()),
    (JSON, (VOTE % '"P\\nQ"').encode()),
    (JSON, b"\xed\xa0\x80"),  # a surrogate encoded as UTF-8: not UTF-8
    (JSON, b"\xff\xfe{}"),
    ("text/plain", (VOTE % '"P"').encode()),  # wrong content types
    ("application/x-www-form-urlencoded", b"participant=P&pair=giraffe-0&choice=left"),
    ("multipart/form-data; boundary=x", b"--x\r\n\r\n--x--"),
    (None, (VOTE % '"P"').encode()),
    ("application/jsonx", (VOTE % '"P"').encode()),
]
HOSTILE_QUERIES = [
    "/api/next?participant=%ED%A0%80",
    "/api/next?participant=%00",
    "/api/next?participant=" + "x" * 3000,
    "/api/next?participant=%FF%FE",
    "/api/next?participant=a&participant=b",
]


REFUSED_WHILE_SENDING = 413  # a body over the cap may be cut off before its answer is read


def post(client: Client, path: str, content_type: str | None, body: bytes) -> int:
    """The status of one POST on a connection of its own (the server closes after a 413)."""
    headers = {"Content-Type": content_type} if content_type else {}
    conn = http.client.HTTPConnection("127.0.0.1", client.conn.port, timeout=10)
    try:
        conn.request("POST", path, body=body, headers=headers)
        response = conn.getresponse()
        response.read()
        return response.status
    except (BrokenPipeError, ConnectionResetError):
        if len(body) > SURVEY_MAX_BODY_BYTES:
            return REFUSED_WHILE_SENDING
        raise
    finally:
        conn.close()


@pytest.mark.parametrize(("content_type", "body"), HOSTILE_VOTES)
def test_a_hostile_vote_is_422(server, content_type: str | None, body: bytes):
    assert post(Client(server.port), "/api/votes", content_type, body) == 422
    assert server.db.votes() == []


@pytest.mark.parametrize(
    ("content_type", "body"),
    [
        (JSON, b'{"invite": "\\ud800"}'),
        (JSON, b"[" * DEEP + b"]" * DEEP),
        (JSON, b'{"invite": ' + b"9" * 4000 + b"}"),
        ("text/plain", b'{"invite": "x"}'),
        (JSON, b"\xed\xa0\x80"),
    ],
)
def test_a_hostile_join_is_422(make_server, content_type: str, body: bytes):
    server = make_server(invites=True)
    assert post(Client(server.port), "/api/participants", content_type, body) == 422


@pytest.mark.parametrize("path", HOSTILE_QUERIES)
def test_a_hostile_query_is_4xx(server, path: str):
    assert Client(server.port).request("GET", path).status in (404, 422)


def test_no_hostile_request_leaves_a_traceback_in_the_log(tmp_path: Path):
    pairs = write_pairs(tmp_path / "survey")
    server = ServerProcess(pairs, tmp_path / "votes.sqlite", "--invites")
    statuses = []
    try:
        client = Client(server.port)
        for content_type, body in HOSTILE_VOTES:
            statuses.append(post(client, "/api/votes", content_type, body))
            statuses.append(post(client, "/api/participants", content_type, body))
        for path in HOSTILE_QUERIES:
            statuses.append(client.request("GET", path).status)
        client.close()
        for _ in range(3):  # a client that leaves halfway through its body
            with socket.create_connection(("127.0.0.1", server.port), timeout=5) as sock:
                sock.sendall(
                    b"POST /api/votes HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                    b"Content-Length: 100\r\n\r\n{"
                )
        assert Client(server.port).request("GET", "/healthz").status == 200
    finally:
        log = server.kill()
    assert all(400 <= status < 500 for status in statuses), statuses
    assert "Traceback" not in log and "Exception" not in log, log


# --- the property ---------------------------------------------------------------------------
json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**60), max_value=10**60)
    | st.floats()
    | st.text(alphabet=st.characters(codec=None), max_size=20),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner),
    max_leaves=12,
)


@st.composite
def requests(
    draw: st.DrawFn, participants: list[str], pairs: list[str]
) -> tuple[str, str | None, bytes, tuple[str, str] | None]:
    """(path, content type, body, the vote it is when it is a well-formed one)."""
    content_type = draw(
        st.sampled_from([JSON, JSON, JSON, "application/json; charset=utf-8", "text/plain", None])
    )
    kind = draw(st.sampled_from(["vote", "vote", "fields", "value", "deep", "bytes", "join"]))
    vote = None
    if kind == "vote":
        vote = (draw(st.sampled_from(participants)), draw(st.sampled_from(pairs)))
        value = {
            "participant": vote[0],
            "pair": vote[1],
            "choice": draw(st.sampled_from(["left", "right"])),
        }
        body = json.dumps(value).encode()
    elif kind == "fields":
        keys = st.sampled_from(["participant", "pair", "choice", "invite", "extra"])
        value = draw(st.dictionaries(keys, json_values | st.sampled_from(participants + pairs)))
        body = json.dumps(value).encode()
    elif kind == "value":
        body = json.dumps(draw(json_values)).encode()
    elif kind == "deep":
        depth = draw(st.integers(min_value=1, max_value=SURVEY_MAX_BODY_BYTES))
        body = (b"[" * depth + b"]" * depth)[: draw(st.integers(0, 2 * SURVEY_MAX_BODY_BYTES))]
    elif kind == "bytes":
        body = draw(st.binary(max_size=600))
    else:
        body = json.dumps(
            draw(json_values | st.fixed_dictionaries({"invite": json_values}))
        ).encode()
    path = "/api/participants" if kind == "join" else "/api/votes"
    return (
        path,
        content_type,
        body,
        vote if content_type and content_type.startswith(JSON) else None,
    )


def test_no_body_gives_a_5xx_and_no_acknowledged_vote_is_lost(make_server, pair_set):
    server = make_server(votes_per_minute=10**7, participants_per_minute=10**7)
    client = Client(server.port)
    participants = [client.join() for _ in range(3)]
    pairs = [p.id for p in pair_set.pairs]
    acknowledged: set[tuple[str, str]] = set()

    @settings(FUZZ, max_examples=int(os.environ.get(EXAMPLES_ENV, HTTP_EXAMPLES)))
    @given(requests(participants, pairs))
    def one_request(request: tuple[str, str | None, bytes, tuple[str, str] | None]) -> None:
        path, content_type, body, vote = request
        status = post(client, path, content_type, body)
        assert status < 500
        if path == "/api/votes" and status == 201:
            assert vote is not None and vote not in acknowledged
            acknowledged.add(vote)
        if vote is not None:
            assert status == (409 if vote in acknowledged and status != 201 else 201)

    try:
        one_request()
    finally:
        client.close()
    stored = [(v.participant, v.pair) for v in server.db.votes()]
    assert sorted(stored) == sorted(acknowledged)
    assert len(acknowledged) > 0
