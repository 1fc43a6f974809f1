"""Every kind of report opened in headless Chromium: no console error, every image loaded,
no request beyond the file itself, and a 3-D view that draws the plan and turns with a drag."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from idfra.report import write_report
from tests.browser import keep_screenshot, open_page, pixels

pytestmark = pytest.mark.slow

COLOURED = 60  # max - min channel: the viewer's background and grid are grey, blocks are not
MIN_COLOURED_SHARE = 0.01
MIN_CHANGED_SHARE = 0.01
DRAG_PX = 160
WHEEL_PX = 600
ZOOM_GROWTH = 1.2


def images_loaded(page: Any) -> tuple[int, int]:
    """(images, images with naturalWidth > 0) on the page."""
    return page.evaluate(
        "() => [document.images.length,"
        " [...document.images].filter(i => i.complete && i.naturalWidth > 0).length]"
    )


def assert_clean(page: Any, log: Any) -> None:
    total, loaded = images_loaded(page)
    assert total > 0 and loaded == total
    assert log.errors == []
    assert all(url.startswith(("file://", "data:")) for url in log.requests), log.requests


def coloured_share(shot: np.ndarray) -> float:
    return float(((shot.max(axis=2) - shot.min(axis=2)) > COLOURED).mean())


def check_viewer(page: Any, name: str) -> np.ndarray:
    """The canvas draws coloured blocks, dragging across it turns them and the wheel zooms."""
    canvas = page.locator("#viewer")
    canvas.scroll_into_view_if_needed()
    before = pixels(canvas.screenshot())
    assert coloured_share(before) > MIN_COLOURED_SHARE
    box = canvas.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + DRAG_PX, y + DRAG_PX / 4, steps=8)
    page.mouse.up()
    after = pixels(canvas.screenshot())
    changed = float((np.abs(after - before).max(axis=2) > 30).mean())
    assert changed > MIN_CHANGED_SHARE
    assert coloured_share(after) > MIN_COLOURED_SHARE
    page.mouse.wheel(0, -WHEEL_PX)  # zoom in: the blocks fill more of the canvas
    page.wait_for_timeout(100)
    zoomed = pixels(canvas.screenshot())
    assert coloured_share(zoomed) > coloured_share(after) * ZOOM_GROWTH
    keep_screenshot(page, f"report-{name}.png")
    return after


@pytest.mark.parametrize("which", ["offline_run", "llm_run", "bloxnet_run"])
def test_run_report_in_chromium(
    which: str, request: pytest.FixtureRequest, browser, tmp_path: Path
):
    run_dir = request.getfixturevalue(which)
    report = write_report(run_dir, tmp_path / "report.html").path
    page, log = open_page(browser, report.as_uri())
    try:
        assert_clean(page, log)
        check_viewer(page, which)
    finally:
        page.context.close()


def test_missing_block_is_drawn_as_a_red_wireframe(llm_run: Path, browser, tmp_path: Path):
    report = write_report(llm_run, tmp_path / "report.html").path
    page, log = open_page(browser, report.as_uri())
    try:
        canvas = page.locator("#viewer")

        def red_pixels() -> int:
            shot = pixels(canvas.screenshot())
            r, g, b = shot[..., 0], shot[..., 1], shot[..., 2]
            return int(((r > 170) & (g < 90) & (b < 90)).sum())

        page.select_option("#scene-select", "0")
        assert red_pixels() == 0
        page.select_option("#scene-select", "1")  # the iteration with the horn stub missing
        assert red_pixels() > 20
        assert "1 missing" in page.locator("#scene-info").inner_text()
        assert log.errors == []
    finally:
        page.context.close()


def test_experiment_report_and_its_run_reports_in_chromium(experiment_dir: Path, browser):
    result = write_report(experiment_dir)
    page, log = open_page(browser, result.path.as_uri())
    try:
        assert_clean(page, log)
        keep_screenshot(page, "report-experiment.png", full_page=True)
        links = page.locator("a.run-report")
        assert links.count() == 2
        links.first.click()
        page.wait_for_load_state("load")
        assert page.url.endswith("/report.html") and page.url != result.path.as_uri()
        assert_clean(page, log)  # its images are linked files beside it
        check_viewer(page, "experiment-run")
    finally:
        page.context.close()


INJECTED = (
    '<script>document.title = "injected";</script>'
    '<a id="js-link" href="javascript:document.title=\'clicked\'">a link</a>'
    '<img id="handler" src="data:," onerror="document.title=\'handler\'">'
)


def test_the_policy_runs_only_the_packages_scripts_and_the_viewer_still_draws(
    tmp_path: Path, browser
):
    """Script, a javascript: link and an inline handler put into the page do not run; the
    hashed three.js and viewer do, and every image of the run loads."""
    from tests.report.tiny import IMAGES_PER_ITERATION, ITERATIONS, tiny_run

    report = write_report(tiny_run(tmp_path / "run")).path
    html = report.read_text()
    title = re.search(r"<title>(.*?)</title>", html).group(1)
    report.write_text(html.replace("<main>", "<main>" + INJECTED, 1))
    page, log = open_page(browser, report.as_uri())
    try:
        assert page.title() == title
        page.click("#js-link")
        page.wait_for_timeout(100)
        assert page.title() == title
        loaded = page.evaluate(
            "() => [...document.images].filter(i => i.id !== 'handler'"
            " && i.complete && i.naturalWidth > 0).length"
        )
        assert loaded == ITERATIONS * IMAGES_PER_ITERATION
        assert log.errors and all("Content Security Policy" in e for e in log.errors), log.errors
        log.errors.clear()
        check_viewer(page, "tiny")
        assert log.errors == []
    finally:
        page.context.close()
