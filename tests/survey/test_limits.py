"""Rate limits per client address: the token bucket, the address a request counts for, and
429 with Retry-After from the server."""

from __future__ import annotations

import pytest

from idfra.config import SURVEY_PARTICIPANTS_PER_MINUTE
from idfra.survey.limits import RateLimiter, client_address, retry_after
from tests.cli_runner import idfra
from tests.survey.helpers import Client


class Clock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def test_a_bucket_allows_a_burst_then_one_request_per_interval():
    clock = Clock()
    limiter = RateLimiter(30, clock=clock)
    assert [limiter.take("a") for _ in range(30)] == [0.0] * 30
    assert limiter.take("a") == pytest.approx(2.0)  # 60 s / 30
    assert limiter.take("b") == 0.0  # another address has its own budget
    clock.now += 1.0
    assert limiter.take("a") == pytest.approx(1.0)  # half a token back: one second to go
    clock.now += 1.0
    assert limiter.take("a") == 0.0
    assert limiter.take("a") == pytest.approx(2.0)
    clock.now += 3600.0
    assert [limiter.take("a") for _ in range(30)] == [0.0] * 30  # full again, not more
    assert limiter.take("a") > 0.0


def test_the_limiter_remembers_a_bounded_number_of_addresses():
    clock = Clock()
    limiter = RateLimiter(1, max_clients=3, clock=clock)
    for address in ("a", "b", "c", "d"):
        assert limiter.take(address) == 0.0
    assert len(limiter) == 3
    assert limiter.take("d") == pytest.approx(60.0)  # recent: still limited
    assert limiter.take("a") == 0.0  # the idlest was forgotten


def test_a_limit_below_one_a_minute_is_refused():
    with pytest.raises(ValueError, match="at least 1"):
        RateLimiter(0)


@pytest.mark.parametrize(("wait", "header"), [(0.01, "1"), (1.0, "1"), (2.0, "2"), (2.01, "3")])
def test_retry_after_is_whole_seconds_rounded_up(wait: float, header: str):
    assert retry_after(wait) == header


def scope(peer: str, forwarded: str | None = None) -> dict:
    headers = [(b"x-forwarded-for", forwarded.encode())] if forwarded else []
    return {"client": (peer, 5000), "headers": headers}


@pytest.mark.parametrize(
    ("peer", "forwarded", "proxy", "address"),
    [
        ("127.0.0.1", "203.0.113.9", False, "127.0.0.1"),
        ("127.0.0.1", "203.0.113.9", True, "203.0.113.9"),
        ("127.0.0.1", "6.6.6.6, 203.0.113.9", True, "203.0.113.9"),  # the proxy's entry
        ("127.0.0.1", None, True, "127.0.0.1"),
        ("2001:db8:1:2:3:4:5:6", None, False, "2001:db8:1:2::/64"),
        ("2001:db8:1:2:ffff::1", None, False, "2001:db8:1:2::/64"),
        ("::ffff:198.51.100.7", None, False, "198.51.100.7"),
        ("127.0.0.1", "not-an-address", True, "not-an-address"),
    ],
)
def test_the_address_a_request_counts_for(peer, forwarded, proxy, address):
    assert client_address(scope(peer, forwarded), proxy_headers=proxy) == address


def test_participant_creation_is_limited_per_address_with_retry_after(make_server):
    server = make_server(participants_per_minute=3)
    client = Client(server.port)
    try:
        assert [client.request("POST", "/api/participants").status for _ in range(3)] == [201] * 3
        conn = client.conn
        conn.request("POST", "/api/participants")
        response = conn.getresponse()
        response.read()
        assert response.status == 429
        assert response.getheader("Retry-After") == "20"
        assert response.getheader("Cache-Control") == "no-store"
        spoofed = client.request(
            "POST", "/api/participants", headers={"X-Forwarded-For": "198.51.100.1"}
        )
        assert spoofed.status == 429  # without --proxy-headers the header is not believed
    finally:
        client.close()
    assert server.db.conn.execute("SELECT COUNT(*) FROM participants").fetchone()[0] == 3


def test_with_proxy_headers_each_forwarded_address_has_its_budget(make_server):
    server = make_server(participants_per_minute=1, proxy_headers=True)
    client = Client(server.port)

    def join(address: str) -> int:
        headers = {"X-Forwarded-For": address}
        return client.request("POST", "/api/participants", headers=headers).status

    try:
        assert [join("198.51.100.1"), join("198.51.100.1"), join("198.51.100.2")] == [201, 429, 201]
    finally:
        client.close()


def test_invitation_attempts_count_against_the_limit(make_server):
    server = make_server(invites=True, participants_per_minute=2)
    (code,) = server.db.add_invites(1)
    client = Client(server.port)
    try:
        guesses = [client.request("POST", "/api/participants", {"invite": f"guess{n}"}).status
                   for n in range(2)]  # fmt: skip
        assert guesses == [403, 403]
        assert client.request("POST", "/api/participants", {"invite": code}).status == 429
    finally:
        client.close()
    assert server.db.invite_counts() == (1, 0)


def test_votes_are_limited_per_address(make_server):
    server = make_server(votes_per_minute=2)
    client = Client(server.port)
    try:
        participant = client.join()
        statuses = []
        for _ in range(3):
            pair = client.next(participant).body["pair"]
            statuses.append(client.vote(participant, pair, "left").status)
        assert statuses == [201, 201, 429]
    finally:
        client.close()
    assert len(server.db.votes()) == 2


def test_the_default_is_thirty_participants_a_minute(server):
    assert SURVEY_PARTICIPANTS_PER_MINUTE == 30
    client = Client(server.port)
    try:
        statuses = [client.request("POST", "/api/participants").status for _ in range(31)]
    finally:
        client.close()
    assert statuses == [201] * 30 + [429]


@pytest.mark.parametrize("option", ["--participants-per-minute", "--votes-per-minute"])
def test_a_rate_below_one_is_bad_input(option: str, pairs_file, tmp_path):
    done = idfra(
        "survey", "serve", str(pairs_file), "--db", str(tmp_path / "v.sqlite"), option, "0"
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr and option in done.stderr


def test_the_address_of_odd_scopes():
    assert client_address({"headers": []}, proxy_headers=False) == "unknown"
    assert client_address({"client": None}, proxy_headers=True) == "unknown"
    assert client_address(scope("x" * 100), proxy_headers=False) == "x" * 64
    two_headers = {
        "client": ("127.0.0.1", 1),
        "headers": [(b"x-forwarded-for", b"6.6.6.6"), (b"x-forwarded-for", b"203.0.113.5")],
    }
    assert client_address(two_headers, proxy_headers=True) == "203.0.113.5"
    other = {"client": ("127.0.0.1", 1), "headers": [(b"x-real-ip", b"203.0.113.5")]}
    assert client_address(other, proxy_headers=True) == "127.0.0.1"
    assert client_address(scope("127.0.0.1", "203.0.113.9,"), proxy_headers=True) == "127.0.0.1"
    assert client_address(scope("127.0.0.1", " 203.0.113.9 "), proxy_headers=True) == (
        "203.0.113.9"
    )


def test_a_limited_request_is_told_so_and_when_to_come_back(make_server):
    server = make_server(votes_per_minute=1)
    client = Client(server.port)
    try:
        participant = client.join()
        pair = client.next(participant).body["pair"]
        assert client.vote(participant, pair, "left").status == 201
        refused = client.vote(participant, pair, "left")
        assert (refused.status, refused.body) == (
            429,
            {"error": "too many requests from this address; try again later"},
        )
    finally:
        client.close()


def test_a_bucket_refills_at_its_rate_and_spends_nothing_when_it_refuses():
    clock = Clock()
    limiter = RateLimiter(6, clock=clock)  # one every 10 s
    assert (limiter.capacity, limiter.per_second) == (6.0, 0.1)
    assert [limiter.take("a") for _ in range(6)] == [0.0] * 6
    assert limiter.take("a") == pytest.approx(10.0)
    assert limiter.take("a") == pytest.approx(10.0)  # the refusal spent nothing
    clock.now += 2.5
    assert limiter.take("a") == pytest.approx(7.5)
    clock.now += 7.5
    assert limiter.take("a") == 0.0
    assert limiter.take("a") == pytest.approx(10.0)
    assert RateLimiter(1).max_clients == 100_000
