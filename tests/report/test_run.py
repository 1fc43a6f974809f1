"""An IDfRA run's report, read as HTML text."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.report import write_report
from tests.report.runs import SHAPE_SCORE
from tests.report.test_run_dir_reading import images

pytestmark = pytest.mark.slow


def srcs(html: str) -> list[str]:
    return re.findall(r'<img[^>]* src="([^"]*)"', html)


def test_offline_run_report_is_one_file_with_every_image_inlined(offline_run: Path, tmp_path: Path):
    result = write_report(offline_run, tmp_path / "r.html")
    html = result.path.read_text()
    assert result.kind == "run"
    assert 'id="iteration-0"' in html and 'id="iteration-1"' not in html
    folder = offline_run / "iterations" / "00"
    execution = json.loads((folder / "execution.json").read_text())
    plan = json.loads((folder / "plan.json").read_text())
    blocks = len(plan["blocks"] if isinstance(plan, dict) else plan)
    assert execution["missing_blocks"] == [] and len(execution["keyframes"]) == blocks + 1
    assert sorted(execution["views"]) == ["diagonal", "front", "side"]
    # the render, the GIF, a keyframe per block and the final frame, three final views
    assert images(html) == {"render": 1, "gif": 1, "keyframe": blocks + 1, "view": 3}
    assert len(srcs(html)) == 1 + 1 + blocks + 1 + 3
    assert sum(src.startswith("data:image/gif") for src in srcs(html)) == 1
    assert all(src.startswith("data:image/") for src in srcs(html))
    assert "https://" not in html and "http://" not in html.replace("http://www.w3.org", "")
    assert "IDfRA run: giraffe" in html and "The Selector's bracket" in html
    assert "THREE" in html and '"scenes"' in html
    check = json.loads((folder / "check.json").read_text())
    assert (
        f"statics: tilt margin {check['tilt_margin_deg']:.1f}° · least placement margin "
        f"{check['placement_margin_mm']:.1f} mm</p>" in html
    )


def test_llm_run_report_shows_model_cost_missing_block_and_shape_score(
    llm_run: Path, tmp_path: Path
):
    html = write_report(llm_run, tmp_path / "r.html").path.read_text()
    summary = json.loads((llm_run / "run.json").read_text())
    assert summary["usage"]["cost_usd"] > 0
    assert f"${summary['usage']['cost_usd']:.4f}" in html
    assert "gpt-4o" in html
    assert "33x33x10-cuboid_1" in html  # iteration 1's missing block
    assert f'class="shape-score">{SHAPE_SCORE}<' in html
    assert "added: horn stub" in html  # what the Replanner changed
    scenes = json.loads(re.search(r'id="scene-data">(.*?)</script>', html, re.S).group(1))
    missing = [[b["name"] for b in s["blocks"] if b["missing"]] for s in scenes["scenes"]]
    assert missing == [[], ["horn stub"]]


def test_an_image_path_leaving_the_run_directory_is_not_followed(llm_run: Path, tmp_path: Path):
    copy = tmp_path / "run"
    shutil.copytree(llm_run, copy)
    marker = copy / "iterations" / "00" / "iteration.json"
    meta = json.loads(marker.read_text())
    secret = tmp_path / "outside.png"
    shutil.copy(copy / meta["render"], secret)
    meta["render"] = "../outside.png"
    marker.write_text(json.dumps(meta))
    html = write_report(copy).path.read_text()
    section = html.split('id="iteration-0"')[1].split('id="iteration-1"')[0]
    assert 'alt="render of iteration 0"' not in section
    assert 'alt="render of iteration 1"' in html


def test_a_damaged_run_file_names_the_file(llm_run: Path, tmp_path: Path):
    copy = tmp_path / "run"
    shutil.copytree(llm_run, copy)
    (copy / "iterations" / "01" / "check.json").write_text("{not json")
    with pytest.raises(InputError, match=r"01/check.json: not valid JSON"):
        write_report(copy)
