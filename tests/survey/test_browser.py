"""Two participants click through every pair in headless Chromium; the results are their
clicks. A third answers with the keyboard."""

from __future__ import annotations

from collections import Counter
from typing import Any

import pytest

from idfra.survey.pairs import PairSet
from tests.browser import keep_screenshot, open_page
from tests.survey.helpers import Client, method_shown

pytestmark = pytest.mark.slow


def wait_for_pair(page: Any, k: int, total: int) -> None:
    page.wait_for_function(
        "([k, n]) => document.getElementById('progress').textContent === `Pair ${k} of ${n}`"
        " && !document.getElementById('survey').hidden",
        arg=[k, total],
    )


def vote_through(page: Any, pairs: PairSet, pattern: str, tally: Counter, screenshot: str) -> None:
    total = len(pairs.pairs)
    page.click("#start")
    for k in range(total):
        wait_for_pair(page, k + 1, total)
        side = "left" if pattern[k % len(pattern)] == "L" else "right"
        target = page.locator("#question").inner_text()
        assert target.startswith("Which looks more like a ") and target.endswith("?")
        url = page.locator(f"#{side}-img").get_attribute("src")
        page.wait_for_function(
            "id => { const i = document.getElementById(id);"
            " return i.complete && i.naturalWidth > 0 }",
            arg=f"{side}-img",
        )
        if k == 1:
            keep_screenshot(page, screenshot)
        tally[
            (target.removeprefix("Which looks more like a ").rstrip("?"), method_shown(pairs, url))
        ] += 1
        page.click(f"#{side}")
    page.wait_for_selector("#done", state="visible")


def test_two_participants_click_through_and_the_results_are_their_clicks(server, pair_set, browser):
    tally: Counter[tuple[str, str]] = Counter()
    pages = []
    try:
        for name, pattern in (("a", "LLR"), ("b", "RLRR")):
            page, log = open_page(browser, server.url + "/", viewport=(1000, 800))
            pages.append(page)
            vote_through(page, pair_set, pattern, tally, f"survey-participant-{name}.png")
            assert log.errors == []
            assert all(u.startswith(server.url) for u in log.requests)
    finally:
        for page in pages:
            page.context.close()
    results = Client(server.port).results().body
    assert results["total_votes"] == 2 * len(pair_set.pairs)
    got = {(t["target"], m): n for t in results["targets"] for m, n in t["votes"].items() if n}
    assert got == dict(tally)


def test_arrow_keys_vote_left_and_right(server, pair_set, browser):
    page, log = open_page(browser, server.url + "/")
    try:
        page.click("#start")
        total = len(pair_set.pairs)
        wanted = []
        for k, key in enumerate(("ArrowLeft", "ArrowRight")):
            wait_for_pair(page, k + 1, total)
            side = "left" if key == "ArrowLeft" else "right"
            wanted.append(method_shown(pair_set, page.locator(f"#{side}-img").get_attribute("src")))
            page.keyboard.press(key)
        wait_for_pair(page, 3, total)
        assert [v.method for v in server.db.votes()] == wanted
        assert [v.choice for v in server.db.votes()] == ["left", "right"]
        assert log.errors == []
    finally:
        page.context.close()


def test_the_page_runs_under_its_policy_without_unsafe_inline(server, pair_set, browser):
    context = browser.new_context()
    page = context.new_page()
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    try:
        response = page.goto(server.url + "/", wait_until="load")
        policy = response.headers["content-security-policy"]
        assert "'sha256-" in policy and "unsafe-inline" not in policy
        page.click("#start")  # the inline script runs: it starts the survey
        wait_for_pair(page, 1, len(pair_set.pairs))
        assert page.locator(".choices").evaluate("e => getComputedStyle(e).display") == "grid"
        assert errors == []  # no "Refused to execute inline script"
    finally:
        context.close()


def test_another_origin_cannot_frame_the_survey(server, browser):
    context = browser.new_context()
    page = context.new_page()
    try:
        page.set_content(f'<iframe src="{server.url}/"></iframe>', wait_until="load")
        frames = [f for f in page.frames if f != page.main_frame]
        assert len(frames) == 1
        assert frames[0].query_selector("#start") is None  # the page was not shown in it
    finally:
        context.close()


def test_an_invitation_link_starts_the_survey_once(make_server, pair_set, browser):
    server = make_server(invites=True)
    (code,) = server.db.add_invites(1)
    pages = []
    try:
        page, log = open_page(browser, f"{server.url}/?invite={code}")
        pages.append(page)
        assert page.locator("#invite").input_value() == code
        assert page.url == server.url + "/"  # the code left the address bar
        page.click("#start")
        wait_for_pair(page, 1, len(pair_set.pairs))
        assert log.errors == []
        assert server.db.invite_counts() == (1, 1)
        again, _ = open_page(browser, f"{server.url}/?invite={code}")
        pages.append(again)
        again.click("#start")
        again.wait_for_function(
            "() => document.getElementById('error').textContent.includes('already been used')"
        )
        assert again.locator("#survey").is_hidden()
        blank, _ = open_page(browser, server.url + "/")
        pages.append(blank)
        assert blank.locator("#invite-row").is_visible()
        blank.click("#start")
        assert blank.locator("#error").inner_text() == "Please enter your invitation code."
    finally:
        for opened in pages:
            opened.context.close()


def test_without_invites_the_code_field_is_hidden(server, browser):
    page, _ = open_page(browser, server.url + "/")
    try:
        assert page.locator("#invite-row").is_hidden()
    finally:
        page.context.close()
