"""What a Blox-Net run's report page holds, read from hand-made run directories (no
simulator): the header, one card per candidate, the scenes and the one shown first."""

from __future__ import annotations

import json
from pathlib import Path

from idfra.baseline.run_files import BloxNetStore
from idfra.report.bloxnet import bloxnet_page
from idfra.report.files import ImageSources
from tests.experiment.helpers import bloxnet_run
from tests.report.tiny import _check, png


def page_of(run: Path):
    store = BloxNetStore(run)
    return bloxnet_page(store, ImageSources(store.files, run / "report.html", inline=False))


def three_candidates(root: Path) -> Path:
    run = bloxnet_run(root, "giraffe", "giraffe")
    summary = json.loads((run / "bloxnet.json").read_text())
    unstable = {"name": "neck", "displacement_mm": 12.5}
    summary.update(
        model="gpt-4o", seed=9, corrections_allowed=2, selected_candidate=1,
        selection_reason="the tallest", usage={"calls": 7, "cost_usd": 0.01234},
        candidates=[
            {"index": 0, "plan": "candidates/00/plan.json", "stable": False, "blocks": 4,
             "first_unstable": unstable, "missing_blocks": ["horn"], "rating_error": "no reply",
             "corrections": [{"round": 1, "instability": unstable, "stable_after": False}]},
            {"index": 1, "plan": "candidates/00/plan.json", "stable": True, "blocks": 5,
             "rating": 8, "guesses": ["giraffe", "llama"]},
            {"index": 2, "stable": False, "error": "the model sent no plan"},
        ],
    )  # fmt: skip
    (run / "bloxnet.json").write_text(json.dumps(summary))
    check = _check()
    check.blocks[0].instance = None  # the set had no block for it
    (run / "candidates" / "00" / "check.json").write_text(check.model_dump_json())
    png(run / "candidates" / "01" / "render.png")
    (run / "candidates" / "01").mkdir(parents=True, exist_ok=True)
    (run / "candidates" / "01" / "rating.json").write_text(
        json.dumps({"rated": True, "reason": "looks like one"})
    )
    return run


def test_the_header_names_the_run_and_its_figures(tmp_path: Path):
    page = page_of(three_candidates(tmp_path / "run"))
    assert page.kind == "bloxnet"
    assert page.header.title == "Blox-Net run: giraffe"
    assert page.header.fields == [
        ("Target", "giraffe"),
        ("Block set", "giraffe"),
        ("Agent", "offline"),
        ("Model", "gpt-4o"),
        ("Seed", "9"),
        ("Candidates", "3"),
        ("Corrections allowed", "2"),
        ("Model calls", "7"),
        ("Cost", "$0.0123"),
    ]
    assert (page.selected, page.selection_reason) == (1, "the tallest")


def test_each_candidate_has_its_card(tmp_path: Path):
    first, second, third = page_of(three_candidates(tmp_path / "run")).candidates
    assert (first.index, first.stable, first.blocks, first.missing_blocks) == (
        0,
        False,
        4,
        ["horn"],
    )
    assert (first.rating, first.guesses, first.rating_note, first.render) == (
        None, None, "no reply", None,
    )  # fmt: skip
    assert first.first_unstable is not None and first.first_unstable.name == "neck"
    assert [(c.round, c.stable_after) for c in first.corrections] == [(1, False)]
    assert (second.index, second.stable, second.rating, second.guesses) == (
        1, True, 8, ["giraffe", "llama"],
    )  # fmt: skip
    assert second.render == "candidates/01/render.png"
    assert second.rating_note == "looks like one"  # no note: the reason
    assert (second.missing_blocks, second.error, second.first_unstable) == ([], None, None)
    assert (third.index, third.error, third.blocks) == (2, "the model sent no plan", 0)


def test_scenes_are_the_candidates_with_a_plan_and_the_selected_one_is_shown_first(
    tmp_path: Path,
):
    page = page_of(three_candidates(tmp_path / "run"))
    assert [(s["label"], s["candidate"]) for s in page.scenes] == [
        ("candidate 0", 0), ("candidate 1", 1),
    ]  # fmt: skip
    first, second = ([b["missing"] for b in s["blocks"]] for s in page.scenes)
    assert first == [True] + [False] * (len(first) - 1)  # its check found no block for one
    assert second == [False] * len(first)  # the same plan, no check of its own
    assert page.default_scene == 1


def test_an_offline_run_without_figures_shows_dashes_and_its_last_scene(tmp_path: Path):
    run = bloxnet_run(tmp_path / "run", "zebra", "giraffe")
    summary = json.loads((run / "bloxnet.json").read_text())
    summary.update(selected_candidate=None)
    summary["candidates"].append({"index": 1, "plan": "candidates/00/plan.json"})
    (run / "bloxnet.json").write_text(json.dumps(summary))
    page = page_of(run)
    fields = dict(page.header.fields)
    assert (fields["Model"], fields["Seed"], fields["Corrections allowed"]) == (
        "none (offline)", "?", "?",
    )  # fmt: skip
    assert (fields["Model calls"], fields["Cost"], fields["Candidates"]) == ("0", "-", "2")
    assert page.default_scene == 1 and page.selected is None


def test_a_rating_note_is_shown_before_its_reason(tmp_path: Path):
    run = three_candidates(tmp_path / "run")
    (run / "candidates" / "01" / "rating.json").write_text(
        json.dumps({"rated": True, "note": "a note", "reason": "a reason"})
    )
    assert page_of(run).candidates[1].rating_note == "a note"


def test_a_lone_candidate_not_selected_is_the_scene_shown_and_no_scene_is_scene_0(tmp_path: Path):
    run = bloxnet_run(tmp_path / "run", "zebra", "giraffe")
    summary = json.loads((run / "bloxnet.json").read_text())
    summary.update(selected_candidate=None)
    (run / "bloxnet.json").write_text(json.dumps(summary))
    assert page_of(run).default_scene == 0
    summary["candidates"] = [{"index": 0, "error": "no plan"}]
    (run / "bloxnet.json").write_text(json.dumps(summary))
    page = page_of(run)
    assert (page.scenes, page.default_scene) == ([], 0)
