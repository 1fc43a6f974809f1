"""Every answer carries the security headers; the CSP allows only the page's own inline code
(by hash); --allowed-host answers other Host headers 400; serving beyond loopback warns."""

from __future__ import annotations

import base64
import hashlib
import http.client
import re

import pytest

from idfra.config import SURVEY_MAX_BODY_BYTES
from idfra.survey.server import serving_warnings
from idfra.survey.settings import ServeSettings
from tests.survey.helpers import ADMIN_TOKEN, Client
from tests.survey.test_body_cap import exchange

ALWAYS = {
    "x-frame-options": "DENY",
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
}


def fetch(
    port: int, method: str, path: str, headers: dict | None = None, body: bytes | None = None
):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        conn.request(method, path, body=body, headers=headers or {})
        response = conn.getresponse()
        return response.status, {k.lower(): v for k, v in response.getheaders()}, response.read()
    finally:
        conn.close()


def answers(server) -> dict[str, tuple[int, dict[str, str]]]:
    client = Client(server.port)
    participant = client.join()
    image = client.next(participant).body["left"]["url"]
    client.close()
    auth = {"Authorization": f"Bearer {ADMIN_TOKEN}"}
    json_type = {"Content-Type": "application/json"}
    requests = {
        "page": ("GET", "/", {}, None),
        "health": ("GET", "/healthz", {}, None),
        "image": ("GET", image, {}, None),
        "no image": ("GET", "/images/nope.png", {}, None),
        "no route": ("GET", "/nowhere", {}, None),
        "join": ("POST", "/api/participants", {}, None),
        "next": ("GET", f"/api/next?participant={participant}", {}, None),
        "next 404": ("GET", "/api/next?participant=nobody", {}, None),
        "vote 422": ("POST", "/api/votes", json_type, b"{"),
        "vote 413": ("POST", "/api/votes", {**json_type, "Content-Length": "99999"}, None),
        "results 401": ("GET", "/api/results", {}, None),
        "results": ("GET", "/api/results", auth, None),
        "method 405": ("DELETE", "/api/votes", {}, None),
    }
    return {
        name: fetch(server.port, method, path, headers, body)[:2]
        for name, (method, path, headers, body) in requests.items()
    }


def test_every_answer_carries_the_security_headers(server):
    got = answers(server)
    assert {name: status for name, (status, _) in got.items()} == {
        "page": 200, "health": 200, "image": 200, "no image": 404, "no route": 404,
        "join": 201, "next": 200, "next 404": 404, "vote 422": 422, "vote 413": 413,
        "results 401": 401, "results": 200, "method 405": 405,
    }  # fmt: skip
    for name, (_, headers) in got.items():
        assert {k: headers.get(k) for k in ALWAYS} == ALWAYS, name
        policy = headers["content-security-policy"]
        assert "frame-ancestors 'none'" in policy and "unsafe-inline" not in policy, name
        if name in ("join", "next", "next 404", "vote 422", "vote 413", "results", "results 401"):
            assert headers["cache-control"] == "no-store", name
    assert got["image"][1]["cache-control"] == "private, max-age=3600"


def test_the_policy_allows_exactly_the_page_s_own_inline_script_and_style(server):
    _, headers, body = fetch(server.port, "GET", "/")
    page = body.decode()
    directives = dict(
        d.strip().split(" ", 1) for d in headers["content-security-policy"].split(";")
    )

    def sources(element: str) -> str:
        blocks = re.findall(rf"<{element}>(.*?)</{element}>", page, re.DOTALL)
        assert len(blocks) == 1
        digest = hashlib.sha256(blocks[0].encode()).digest()
        return f"'sha256-{base64.b64encode(digest).decode()}'"

    assert directives["script-src"] == sources("script")
    assert directives["style-src"] == sources("style")
    assert directives["default-src"] == "'none'"
    assert directives["connect-src"] == "'self'"
    assert "<script " not in page and " style=" not in page and " on" + "click=" not in page


def test_only_the_allowed_hosts_are_answered(make_server):
    server = make_server(allowed_hosts=("survey.example", "127.0.0.1"))
    for host, status in [
        ("survey.example", 200),
        (f"127.0.0.1:{server.port}", 200),
        ("evil.example", 400),
        ("survey.example.evil.example", 400),
    ]:
        got, headers, _ = fetch(server.port, "GET", "/healthz", {"Host": host})
        assert got == status, host
        assert headers["x-frame-options"] == "DENY"


def test_another_host_is_refused_before_its_body_is_measured(make_server):
    server = make_server(allowed_hosts=("survey.example",))
    body = b"x" * (SURVEY_MAX_BODY_BYTES + 1)  # over the cap: 413 were it measured first
    request = (
        f"POST /api/votes HTTP/1.1\r\nHost: evil.example\r\nConnection: close\r\n"
        f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n\r\n"
    ).encode()
    reply, closed = exchange(server.port, request + body)
    assert reply.startswith(b"HTTP/1.1 400 ") and closed
    assert reply.endswith(b"Invalid host header")


def test_any_host_is_answered_without_allowed_hosts(server):
    assert fetch(server.port, "GET", "/healthz", {"Host": "anything.example"})[0] == 200


@pytest.mark.parametrize(
    ("host", "settings", "count"),
    [
        ("0.0.0.0", ServeSettings(), 1),
        ("192.0.2.10", ServeSettings(), 1),
        ("::", ServeSettings(), 1),
        ("survey.example", ServeSettings(), 1),
        ("0.0.0.0", ServeSettings(allowed_hosts=("survey.example",)), 0),
        ("0.0.0.0", ServeSettings(allowed_hosts=("s.example",), proxy_headers=True), 1),
        ("127.0.0.1", ServeSettings(), 0),
        ("127.0.0.1", ServeSettings(proxy_headers=True), 0),
        ("::1", ServeSettings(), 0),
        ("localhost", ServeSettings(), 0),
    ],
)
def test_serving_beyond_loopback_without_allowed_hosts_warns(host, settings, count: int):
    warnings = serving_warnings(host, settings)
    assert len(warnings) == count
    if count and not settings.allowed_hosts:
        assert warnings[0].startswith(f"warning: serving on {host} without --allowed-host")
