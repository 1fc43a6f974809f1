"""What the survey app answers, word for word: bodies, messages and headers of each route."""

from __future__ import annotations

import http.client
from collections.abc import Iterator

import pytest

from idfra.survey import SurveyServer
from idfra.survey.order import participant_order
from idfra.survey.pairs import PairSet
from tests.survey.helpers import ADMIN_TOKEN, Client


@pytest.fixture
def client(server: SurveyServer) -> Iterator[Client]:
    c = Client(server.port)
    yield c
    c.close()


def raw(port: int, method: str, path: str, headers: dict | None = None):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        conn.request(method, path, headers=headers or {})
        response = conn.getresponse()
        return response.status, {k.lower(): v for k, v in response.getheaders()}, response.read()
    finally:
        conn.close()


def test_the_page_is_not_cached_and_says_whether_invitations_are_needed(make_server):
    for invites, mark in [(False, "off"), (True, "required")]:
        server = make_server(invites=invites)
        status, headers, body = raw(server.port, "GET", "/")
        assert status == 200 and headers["cache-control"] == "no-store"
        assert headers["content-type"].startswith("text/html")
        assert f'<body data-invites="{mark}">'.encode() in body
        assert b"{{invites}}" not in body


def test_health_counts_the_pairs_served(client: Client):
    assert client.request("GET", "/healthz").body == {"pairs": 6}


def test_next_names_the_participant_s_pair_its_images_and_the_progress(
    client: Client, server: SurveyServer, pair_set: PairSet
):
    participant = client.join()
    seed = server.db.participant_seed(participant)
    assert seed is not None
    order = participant_order(pair_set.pairs, seed, swap=True)
    for done, showing in enumerate(order[:3]):
        answer = client.next(participant)
        assert answer.status == 200
        assert answer.body == {
            "pair": showing.pair.id,
            "target": showing.pair.target,
            "left": {"url": f"/images/{showing.left_key}"},
            "right": {"url": f"/images/{showing.right_key}"},
            "done": done,
            "total": 6,
        }
        vote = client.vote(participant, showing.pair.id, "right")
        assert vote.status == 201 and vote.body == {"vote": done + 1}
    stored = server.db.votes()
    assert [(v.pair, v.choice, v.swapped, v.method) for v in stored] == [
        (s.pair.id, "right", s.swapped, s.right_method) for s in order[:3]
    ]


def test_without_swapping_every_pair_is_shown_as_the_file_has_it(make_server, pair_set: PairSet):
    server = make_server(swap=False)
    client = Client(server.port)
    try:
        participant = client.join()
        by_id = pair_set.by_id()
        while (answer := client.next(participant)).status == 200:
            pair = by_id[answer.body["pair"]]
            assert answer.body["left"]["url"] == f"/images/{pair.left.key}"
            assert client.vote(participant, pair.id, "left").status == 201
        votes = server.db.votes()
        assert len(votes) == 6 and not any(v.swapped for v in votes)
        assert [v.method for v in votes] == [by_id[v.pair].left_method for v in votes]
    finally:
        client.close()


def test_the_participant_query_is_required_and_bounded(client: Client):
    assert client.request("GET", "/api/next").body == {
        "error": "the query parameter 'participant' is required"
    }
    assert client.request("GET", "/api/next?participant=").status == 422
    too_long = client.next("p" * 201)
    assert too_long.status == 422
    assert too_long.body == {"error": "the query parameter 'participant' is too long"}
    longest = client.next("p" * 200)
    assert (longest.status, longest.body) == (404, {"error": "unknown participant"})


def test_refused_votes_say_why(client: Client):
    participant = client.join()
    pair = client.next(participant).body["pair"]
    assert client.vote("nobody", pair, "left").body == {"error": "unknown participant"}
    assert client.vote(participant, "no-such-pair", "left").body == {"error": "unknown pair"}
    assert client.vote(participant, pair, "left").status == 201
    again = client.vote(participant, pair, "left")
    assert again.body == {"error": "this participant has already voted on this pair"}
    bad = client.request(
        "POST", "/api/votes", {"participant": participant, "pair": pair, "choice": "up"}
    )
    assert bad.status == 422 and bad.body["error"].startswith("choice: ")
    text = client.request("POST", "/api/votes", b"{}", {"Content-Type": "text/plain"})
    assert text.body == {"error": "the body must be application/json"}


def test_joining_takes_an_empty_body_and_refuses_a_bad_one(client: Client):
    assert client.request("POST", "/api/participants").status == 201
    assert client.request("POST", "/api/participants", {}).status == 201
    ignored = client.request("POST", "/api/participants", {"invite": "unknown-code"})
    assert ignored.status == 201  # no invitations: a code is not looked at
    bad = client.request("POST", "/api/participants", {"invite": 5})
    assert bad.status == 422 and bad.body["error"].startswith("invite: ")


def test_an_invitation_survey_says_what_it_needs(make_server):
    server = make_server(invites=True)
    client = Client(server.port)
    try:
        missing = client.request("POST", "/api/participants", {})
        assert (missing.status, missing.body) == (
            403,
            {"error": 'this survey is by invitation: the body needs {"invite": CODE}'},
        )
        unknown = client.request("POST", "/api/participants", {"invite": "unknown-code"})
        assert (unknown.status, unknown.body) == (
            403,
            {"error": "this invitation code is not known"},
        )
    finally:
        client.close()


@pytest.mark.parametrize("scheme", ["Bearer", "bearer", "BEARER"])
def test_the_results_take_the_token_under_any_case_of_bearer(server: SurveyServer, scheme: str):
    status, _, _ = raw(server.port, "GET", "/api/results",
                       {"Authorization": f"{scheme} {ADMIN_TOKEN}"})  # fmt: skip
    assert status == 200


def test_the_results_take_the_token_after_more_than_one_space(server: SurveyServer):
    status, _, _ = raw(server.port, "GET", "/api/results",
                       {"Authorization": f"Bearer   {ADMIN_TOKEN}"})  # fmt: skip
    assert status == 200


def test_a_refused_results_request_names_the_header_and_the_scheme(server: SurveyServer):
    status, headers, body = raw(server.port, "GET", "/api/results", {"Authorization": "Bearer x"})
    assert status == 401 and headers["www-authenticate"] == "Bearer"
    assert body == b'{"error":"needs Authorization: Bearer <admin token>"}'
    assert headers["cache-control"] == "no-store"


def test_images_are_cached_an_hour_and_an_unknown_key_is_404(
    server: SurveyServer, pair_set: PairSet
):
    image = pair_set.pairs[0].left
    status, headers, body = raw(server.port, "GET", f"/images/{image.key}")
    assert status == 200 and body == image.path.read_bytes()
    assert headers["cache-control"] == "private, max-age=3600"
    status, _, body = raw(server.port, "GET", "/images/0123456789abcdef0123.png")
    assert (status, body) == (404, b'{"error":"no such image"}')


def test_unknown_routes_and_methods_are_json_errors(server: SurveyServer):
    assert raw(server.port, "GET", "/nowhere")[::2] == (404, b'{"error":"Not Found"}')
    assert raw(server.port, "GET", "/api/votes")[::2] == (405, b'{"error":"Method Not Allowed"}')


def test_a_wait_under_a_second_is_still_a_refusal(make_server):
    server = make_server(votes_per_minute=60)  # a token a second: every wait is under 1 s
    client = Client(server.port)
    try:
        statuses = [client.request("POST", "/api/votes", b"{").status for _ in range(80)]
    finally:
        client.close()
    assert statuses[:60] == [422] * 60  # each counted before its body is read
    assert 429 in statuses[60:]
