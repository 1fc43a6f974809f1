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
