"""``idfra evaluate`` takes a Blox-Net run directory wherever it takes runs."""

from __future__ import annotations

import json
from pathlib import Path

from tests.cli_runner import idfra_in_process as idfra
from tests.evaluation.helpers import one_error_line, ranking_with, write_png
from tests.experiment.helpers import bloxnet_run


def test_feasibility_and_recognition_read_a_bloxnet_run(tmp_path: Path, fake_openai):
    run = bloxnet_run(tmp_path / "bx", "Zebra", "giraffe")
    write_png(run / "candidates" / "00" / "render.png")
    done = idfra("evaluate", "feasibility", str(run), "--n", "1", "--json")
    assert done.returncode == 0, done.stderr
    [row] = json.loads(done.stdout)["rows"]
    assert row["name"] == "Zebra" and row["blockset"] == "giraffe" and row["trials"] == 1
    fake_openai.default = ranking_with("Zebra", 2)
    done = idfra(
        "evaluate", "recognition", str(run), "--trials", "2", "--base-url", fake_openai.url,
        "--json",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    [image] = json.loads(done.stdout)["images"]
    assert image["target"] == "Zebra" and image["mean_rank"] == 2
    assert image["image"].endswith("candidates/00/render.png")
    line = one_error_line(idfra("evaluate", "iterations", str(run)))
    assert "a Blox-Net run has candidates, not iterations" in line
