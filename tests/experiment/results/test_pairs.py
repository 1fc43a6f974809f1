"""The survey pairs: both methods side by side per target and run, sides from the seed."""

from __future__ import annotations

import json
from pathlib import Path

from idfra.experiment.results.designs import Design
from idfra.experiment.results.pairs import left_first, survey_pairs
from tests.evaluation.helpers import write_png


def design(tmp_path: Path, method: str, target: str, run: int) -> Design:
    image = write_png(tmp_path / "renders" / f"{method}-{target}-{run}.png")
    return Design(method, target, "giraffe", run, tmp_path, tmp_path / "p.json", image, 0.8)


def test_a_pair_per_target_and_run_with_both_methods(tmp_path: Path):
    designs = [
        design(tmp_path, m, t, r)
        for m in ("idfra", "bloxnet")
        for t in ("Giraffe", "Taj Mahal")
        for r in (0, 1)
    ]
    designs.append(design(tmp_path, "idfra", "Shark", 0))  # no Blox-Net design: no pair
    value = survey_pairs(designs, tmp_path / "results", seed=7)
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
            assert image.is_file() and pair[side]["image"].startswith("images/")
            assert pair[side]["method"] in image.name
    sides = {left_first(seed, "Giraffe", 0) for seed in range(16)}
    assert sides == {True, False}  # the seed decides, not a fixed side
