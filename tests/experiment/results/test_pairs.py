"""The survey pairs: both methods side by side per target and run, sides from the seed; a pair
whose two renders are byte-identical is reported and left out unless allowed."""

from __future__ import annotations

import json
import os
import zlib
from pathlib import Path

from idfra.experiment.results.designs import Design
from idfra.experiment.results.pairs import left_first, survey_pairs
from tests.evaluation.helpers import write_png


def design(tmp_path: Path, method: str, target: str, run: int, colour=None) -> Design:
    """A design with a render of its own: its colour follows from (method, target, run)."""
    if colour is None:
        code = zlib.crc32(f"{method}/{target}/{run}".encode())
        colour = (code & 0xFF, (code >> 8) & 0xFF, (code >> 16) & 0xFF)
    image = write_png(tmp_path / "renders" / f"{method}-{target}-{run}.png", colour)
    return Design(method, target, "giraffe", run, tmp_path, tmp_path / "p.json", image, 0.8)


def test_a_pair_per_target_and_run_with_both_methods(tmp_path: Path):
    designs = [
        design(tmp_path, m, t, r)
        for m in ("idfra", "bloxnet")
        for t in ("Giraffe", "Taj Mahal")
        for r in (0, 1)
    ]
    renders = {(d.method, d.target, d.run): d.render.read_bytes() for d in designs}
    assert len(set(renders.values())) == 8  # every render differs from every other
    designs.append(design(tmp_path, "idfra", "Shark", 0))  # no Blox-Net design: no pair
    said: list[str] = []
    value = survey_pairs(designs, tmp_path / "results", seed=7, say=said.append)
    assert said == []
    folder = tmp_path / "results" / "survey"
    assert json.loads((folder / "pairs.json").read_text()) == value
    pairs = value["pairs"]
    assert [(p["id"], p["target"], p["run"]) for p in pairs] == [
        ("giraffe-0", "Giraffe", 0), ("giraffe-1", "Giraffe", 1),
        ("taj-mahal-0", "Taj Mahal", 0), ("taj-mahal-1", "Taj Mahal", 1),
    ]  # fmt: skip
    for pair in pairs:
        left_is_idfra = left_first(7, pair["target"], pair["run"])
        assert pair["left"]["method"] == ("idfra" if left_is_idfra else "bloxnet")
        assert pair["right"]["method"] == ("bloxnet" if left_is_idfra else "idfra")
        for side in ("left", "right"):
            image = folder / pair[side]["image"]
            assert pair[side]["image"].startswith("images/")
            # the copied picture is that method's own render, not the other's
            assert (
                image.read_bytes() == renders[(pair[side]["method"], pair["target"], pair["run"])]
            )
    assert {left_first(7, p["target"], p["run"]) for p in pairs} == {True, False}
    sides = {left_first(seed, "Giraffe", 0) for seed in range(16)}
    assert sides == {True, False}  # the seed decides, not a fixed side


def test_a_pair_of_byte_identical_renders_is_reported_and_left_out_unless_allowed(
    tmp_path: Path,
):
    designs = [
        design(tmp_path, "idfra", "Giraffe", 0, colour=(9, 9, 9)),
        design(tmp_path, "bloxnet", "Giraffe", 0, colour=(9, 9, 9)),
        design(tmp_path, "idfra", "Giraffe", 1),
        design(tmp_path, "bloxnet", "Giraffe", 1),
    ]
    said: list[str] = []
    value = survey_pairs(designs, tmp_path / "a", seed=7, say=said.append)
    assert [p["id"] for p in value["pairs"]] == ["giraffe-1"]
    assert said == [
        "warning: survey pair giraffe-0: both methods' renders are byte-identical "
        "(idfra-Giraffe-0.png, bloxnet-Giraffe-0.png); left out"
    ]
    said.clear()
    kept = survey_pairs(designs, tmp_path / "b", seed=7, allow_identical=True, say=said.append)
    assert [p["id"] for p in kept["pairs"]] == ["giraffe-0", "giraffe-1"]
    assert len(said) == 1 and said[0].endswith("; kept (--allow-identical)")


def test_the_sides_are_a_fixed_draw_of_the_seed_the_target_and_the_run(tmp_path: Path):
    draws = [left_first(seed, "giraffe", run) for seed in range(3) for run in range(3)]
    assert draws == [True, True, True, False, True, False, False, False, True]
    # the target is read as its slug: the same pair in any spelling keeps its sides
    assert [left_first(1, "Giraffe!", run) for run in range(3)] == [False, True, False]
    designs = [design(tmp_path, m, "Giraffe", 1) for m in ("bloxnet", "idfra")]
    (pair,) = survey_pairs(designs, tmp_path / "results", seed=2, say=print)["pairs"]
    assert pair == {
        "id": "giraffe-1",
        "target": "Giraffe",
        "run": 1,
        "left": {"method": "bloxnet", "image": "images/giraffe-1-bloxnet.png"},
        "right": {"method": "idfra", "image": "images/giraffe-1-idfra.png"},
    }


def test_a_design_without_its_counterpart_leaves_the_later_pairs(tmp_path: Path):
    designs = [
        design(tmp_path, "idfra", "Shark", 0),  # no Blox-Net design of the shark
        design(tmp_path, "idfra", "Giraffe", 0),
        design(tmp_path, "bloxnet", "Giraffe", 0),
    ]
    value = survey_pairs(designs, tmp_path / "results", seed=7)
    assert [p["id"] for p in value["pairs"]] == ["giraffe-0"]


def test_renders_that_differ_only_in_content_are_a_pair(tmp_path: Path):
    # same size and the same modification time: only their bytes tell them apart
    one = design(tmp_path, "idfra", "Giraffe", 0, colour=(10, 20, 30))
    other = design(tmp_path, "bloxnet", "Giraffe", 0, colour=(30, 20, 10))
    assert one.render.stat().st_size == other.render.stat().st_size
    os.utime(other.render, ns=(one.render.stat().st_atime_ns, one.render.stat().st_mtime_ns))
    said: list[str] = []
    value = survey_pairs([one, other], tmp_path / "results", seed=7, say=said.append)
    assert [p["id"] for p in value["pairs"]] == ["giraffe-0"] and said == []
