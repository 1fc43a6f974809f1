"""The survey's JSON API over real HTTP: every status, seeded orders, images by key only,
and 20 participants voting at once."""

from __future__ import annotations

import http.client
import threading
from collections import Counter
from pathlib import Path

import pytest

from idfra.survey import open_existing
from idfra.survey.pairs import PairSet
from tests.survey.helpers import ADMIN_TOKEN, Client, method_shown

PARTICIPANTS = 20


@pytest.fixture
def client(server) -> Client:
    c = Client(server.port)
    yield c
    c.close()


def test_a_participant_votes_through_every_pair_then_gets_204(client: Client, pair_set: PairSet):
    participant = client.join()
    seen = []
    for k in range(len(pair_set.pairs)):
        answer = client.next(participant)
        assert answer.status == 200
        body = answer.body
        assert set(body) == {"pair", "target", "left", "right", "done", "total"}
        assert (body["done"], body["total"]) == (k, len(pair_set.pairs))
        assert body["target"] == pair_set.by_id()[body["pair"]].target
        seen.append(body["pair"])
        assert client.vote(participant, body["pair"], "left").status == 201
    assert sorted(seen) == sorted(p.id for p in pair_set.pairs)
    assert client.next(participant).status == 204


def test_second_vote_on_a_pair_is_409_and_not_counted(client: Client, server):
    participant = client.join()
    pair = client.next(participant).body["pair"]
    assert client.vote(participant, pair, "left").status == 201
    again = client.vote(participant, pair, "right")
    assert again.status == 409
    assert client.results().body["total_votes"] == 1


def test_unknown_participant_or_pair_is_404(client: Client):
    participant = client.join()
    pair = client.next(participant).body["pair"]
    assert client.vote("not-a-participant", pair, "left").status == 404
    assert client.vote(participant, "no-such-pair", "left").status == 404
    assert client.next("not-a-participant").status == 404


@pytest.mark.parametrize(
    "body",
    [
        b"{not json",
        b"[]",
        b'"left"',
        {"participant": "P", "pair": "giraffe-0"},
        {"participant": "P", "pair": "giraffe-0", "choice": "up"},
        {"participant": "P", "pair": "giraffe-0", "choice": 1},
        {"participant": 7, "pair": "giraffe-0", "choice": "left"},
        {"participant": "P", "pair": "giraffe-0", "choice": "left", "extra": True},
        b"\xff\xfe",
    ],
)
def test_malformed_vote_is_422(client: Client, body):
    participant = client.join()
    if isinstance(body, dict) and body.get("participant") == "P":
        body = {**body, "participant": participant}
    assert client.request("POST", "/api/votes", body).status == 422


def test_next_without_a_participant_is_422(client: Client):
    assert client.request("GET", "/api/next").status == 422


def test_participant_ids_are_long_random_tokens(client: Client):
    ids = {client.join() for _ in range(5)}
    assert len(ids) == 5
    assert all(
        len(token) >= 22 and token.replace("-", "").replace("_", "").isalnum() for token in ids
    )


@pytest.mark.parametrize("header", [None, "Bearer wrong-token", f"Basic {ADMIN_TOKEN}", "Bearer"])
def test_results_need_the_admin_token(client: Client, header: str | None):
    headers = {"Authorization": header} if header else {}
    assert client.request("GET", "/api/results", headers=headers).status == 401
    assert client.results().status == 200


@pytest.mark.parametrize(
    "path",
    [
        "/images/../pairs.json",
        "/images/..%2Fpairs.json",
        "/images/%2e%2e%2fpairs.json",
        "/images/..%2F..%2F..%2F..%2Fetc%2Fpasswd",
        "/images/pairs.json",
        "/images/images%2Fgiraffe-0-idfra.png",
        "/images//etc/passwd",
        "/../pairs.json",
    ],
)
def test_path_traversal_on_the_image_route_is_404(server, path: str):
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=5)
    try:
        conn.putrequest("GET", path, skip_host=False)  # sent as written, not normalised
        conn.endheaders()
        response = conn.getresponse()
        body = response.read()
    finally:
        conn.close()
    assert response.status == 404
    assert b"root:" not in body and b'"pairs"' not in body


def test_images_are_served_by_key_with_their_type(client: Client, pair_set: PairSet):
    participant = client.join()
    body = client.next(participant).body
    for side in ("left", "right"):
        conn = client.conn
        conn.request("GET", body[side]["url"])
        response = conn.getresponse()
        data = response.read()
        assert response.status == 200 and response.getheader("content-type") == "image/png"
        assert data.startswith(b"\x89PNG")
    assert "idfra" not in body["left"]["url"] and "bloxnet" not in body["left"]["url"]


def test_each_participant_has_a_seeded_order_and_the_side_swap_is_recorded(
    client: Client, pair_set: PairSet, server, tmp_path: Path
):
    orders = []
    shown_left = {}
    for _ in range(6):
        participant = client.join()
        order = []
        while (answer := client.next(participant)).status == 200:
            pair = answer.body["pair"]
            order.append(pair)
            shown_left[(participant, pair)] = method_shown(pair_set, answer.body["left"]["url"])
            assert client.vote(participant, pair, "left").status == 201
        orders.append(tuple(order))
    assert len(set(orders)) > 1  # 6 participants, 720 orders: the same one six times is no shuffle
    votes = server.db.votes()
    by_id = pair_set.by_id()
    assert len(votes) == 6 * len(pair_set.pairs)
    for vote in votes:
        assert vote.method == shown_left[(vote.participant, vote.pair)]  # "left" meant that one
        assert vote.swapped == (vote.method != by_id[vote.pair].left_method)
    assert {v.swapped for v in votes} == {True, False}


def test_twenty_concurrent_participants_lose_and_double_no_vote(make_server, pair_set: PairSet):
    server = make_server(votes_per_minute=100 * PARTICIPANTS * len(pair_set.pairs))
    expected: Counter[tuple[str, str]] = Counter()
    answered: list[tuple[str, str]] = []
    failures: list[str] = []
    lock = threading.Lock()
    start = threading.Barrier(PARTICIPANTS)

    def participant_session(n: int) -> None:
        client = Client(server.port)
        try:
            participant = client.join()
            start.wait(timeout=30)
            while (answer := client.next(participant)).status == 200:
                pair = answer.body["pair"]
                choice = "left" if (n + answer.body["done"]) % 3 else "right"
                vote = client.vote(participant, pair, choice)
                repeat = client.vote(participant, pair, choice)
                if vote.status != 201 or repeat.status != 409:
                    failures.append(f"{n}: {vote.status}, then {repeat.status}")
                    return
                method = method_shown(pair_set, answer.body[choice]["url"])
                with lock:
                    answered.append((participant, pair))
                    expected[(by_id[pair].target, method)] += 1
        except Exception as exc:  # reported below, so a thread's failure fails the test
            failures.append(f"{n}: {exc!r}")
        finally:
            client.close()

    by_id = pair_set.by_id()
    threads = [threading.Thread(target=participant_session, args=(n,)) for n in range(PARTICIPANTS)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    assert failures == []
    assert len(answered) == PARTICIPANTS * len(pair_set.pairs) == len(set(answered))
    stored = [(v.participant, v.pair) for v in server.db.votes()]
    assert sorted(stored) == sorted(answered)
    results = Client(server.port).results().body
    assert results["total_votes"] == len(answered)
    got = {(t["target"], m): n for t in results["targets"] for m, n in t["votes"].items()}
    assert got == {key: expected.get(key, 0) for key in got}
    assert sum(got.values()) == len(answered)


def test_results_and_export_read_the_database_offline(server, client: Client, tmp_path: Path):
    participant = client.join()
    pair = client.next(participant).body["pair"]
    client.vote(participant, pair, "right")
    db = open_existing(server.db.path)
    try:
        assert db.votes()[0].pair == pair and db.votes()[0].choice == "right"
    finally:
        db.close()
