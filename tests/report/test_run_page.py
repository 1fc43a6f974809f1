"""What a run's report page holds, read from a tiny hand-made run (no simulator): the header
facts, each iteration's card, the selection, the chart's points and the scenes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.pipeline import RunStore
from idfra.report.files import ImageSources
from idfra.report.run import run_page
from tests.report.tiny import BLOCKS, KEYFRAMES, VIEWS, tiny_run


def page_of(run: Path, inline: bool = False):
    store = RunStore(run)
    return run_page(store, ImageSources(store.files, run / "report.html", inline=inline))


def test_the_header_names_the_run_and_its_figures(tmp_path: Path):
    page = page_of(tiny_run(tmp_path / "run"))
    assert page.kind == "run"
    assert page.header.title == "IDfRA run: giraffe"
    assert page.header.fields == [
        ("Target", "giraffe"),
        ("Block set", "giraffe"),
        ("Agent", "offline"),
        ("Model", "none (offline)"),
        ("Seed", "3"),
        ("Iterations", "2 of 2"),
        ("Model calls", "0"),
        ("Cost", "$0.0000"),
        ("Time", "3.0 s"),
    ]


def test_each_iteration_has_its_card_with_images_robot_and_changes(tmp_path: Path):
    page = page_of(tiny_run(tmp_path / "run"))
    first, second = page.cards
    assert [c.index for c in page.cards] == [0, 1]
    assert first.render == "iterations/00/render.png"
    assert first.keyframes == [
        ("00 block00", "iterations/00/keyframes/00_block00.png"),
        ("01 block01", "iterations/00/keyframes/01_block01.png"),
        ("02 final", "iterations/00/keyframes/02_final.png"),
    ]
    assert len(second.keyframes) == KEYFRAMES
    assert first.views == [(v, f"iterations/00/final_{v}.png") for v in VIEWS]
    assert first.gif == "iterations/00/execution.gif"
    assert first.failed is None and first.blocks_used == BLOCKS
    assert (first.seconds, first.cost_usd) == (1.5, 0.0)
    assert first.feedback_texts == [("Resemblance", "resemblance of iteration 0")]
    assert first.robot is not None
    robot = first.robot
    assert (robot.success, robot.blocks_placed, robot.blocks_correct, robot.blocks_total) == (
        True, BLOCKS, BLOCKS, BLOCKS,
    )  # fmt: skip
    assert (robot.events, robot.wall_seconds) == ([], 1.0)
    assert first.changes is None  # nothing before the first
    assert second.changes is not None
    assert [(m.name, m.distance_mm) for m in second.changes.moved] == [
        ("leg 0", 10.0), ("leg 1", 10.0),
    ]  # fmt: skip


def test_the_selection_bracket_chart_and_scenes(tmp_path: Path):
    page = page_of(tiny_run(tmp_path / "run"))
    assert (page.selected, page.selection_reason) == (1, "the later one")
    assert page.bracket_columns == ["a", "b", "winner"]
    assert page.bracket == [{"a": 0, "b": 1, "winner": 1}]
    assert page.default_scene == 1
    assert [s["label"] for s in page.scenes] == ["iteration 0", "iteration 1"]
    assert [len(s["blocks"]) for s in page.scenes] == [BLOCKS, BLOCKS]
    assert page.scenes[1]["blocks"][0]["center"] == [-30.0, 0.0, 12.5]
    assert page.chart is not None
    used, missing = page.chart.series
    assert [y for _, y in used.points] == [page.chart.plot_top] * 2  # 2 of 2 blocks: the top
    assert [y for _, y in missing.points] == [page.chart.plot_bottom] * 2
    assert [(m.row, m.value) for m in page.chart.marks] == [
        ("stable", True), ("built", True), ("stable", True), ("built", True),
    ]  # fmt: skip


def test_inline_images_are_data_uris(tmp_path: Path):
    page = page_of(tiny_run(tmp_path / "run"), inline=True)
    card = page.cards[0]
    assert card.render is not None and card.render.startswith("data:image/png;base64,")
    assert card.gif is not None and card.gif.startswith("data:image/gif;base64,")


def test_without_a_selection_the_summary_s_choice_and_else_the_last_scene(tmp_path: Path):
    run = tiny_run(tmp_path / "run")
    (run / "selection.json").unlink()
    page = page_of(run)
    assert (page.selected, page.selection_reason, page.bracket_columns) == (1, None, [])
    summary = json.loads((run / "run.json").read_text())
    summary["selected_iteration"] = 0
    (run / "run.json").write_text(json.dumps(summary))
    assert page_of(run).default_scene == 0
    summary["selected_iteration"] = None
    (run / "run.json").write_text(json.dumps(summary))
    chosen = page_of(run)
    assert chosen.selected is None and chosen.default_scene == 1


def test_a_run_of_only_its_config_is_bad_input_naming_it(tmp_path: Path):
    run = tiny_run(tmp_path / "run")
    for path in sorted(run.rglob("*"), reverse=True):
        if path.name != "config.json" and path.is_file():
            path.unlink()
    with pytest.raises(InputError, match=r"an idfra run directory with no complete iteration$"):
        page_of(run)
