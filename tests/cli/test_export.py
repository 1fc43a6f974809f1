"""`idfra export urscript`: files, the JSON object, a measured layout, bad input."""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

from tests.cli_runner import idfra

PLAN = [
    {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 50}, "position": {"x": 0, "y": 0}},
    {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 25}, "position": {"x": 0, "y": 0}},
]
LAYOUT = {
    "blocks": [
        {"instance": "25x25x50-cuboid_1", "position": {"x": -160, "y": 150}, "yaw": 20},
        {"instance": "25x25x25-cuboid_1", "position": {"x": 160, "y": 150}, "yaw": -10},
    ]
}


_idfra = partial(idfra, timeout=240)


def test_export_from_a_layout_picks_where_the_layout_says(tmp_path: Path):
    plan, layout = tmp_path / "plan.json", tmp_path / "layout.json"
    plan.write_text(json.dumps(PLAN))
    layout.write_text(json.dumps(LAYOUT))
    script = tmp_path / "build.script"
    done = _idfra(
        "export", "urscript", str(plan), "--blocks", "printed", "--layout", str(layout),
        "--out", str(script), "--json",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert script.read_text().startswith("def build():")
    assert json.loads(Path(result["waypoints"]).read_text())["steps"] == result["steps"]
    post = result["blocks"][0]
    # layout (-160, 150) mm in the plan frame is (-0.16, -0.35) m in the world, top at 50 mm
    assert abs(post["pick_tip_m"][0] + 0.16) < 1e-3 and abs(post["pick_tip_m"][1] + 0.35) < 1e-3
    assert abs(post["pick_tip_m"][2] - 0.05) < 1e-3


def test_layout_without_a_block_of_the_plan_is_exit_2(tmp_path: Path):
    plan, layout = tmp_path / "plan.json", tmp_path / "layout.json"
    plan.write_text(json.dumps(PLAN))
    layout.write_text(json.dumps({"blocks": LAYOUT["blocks"][:1]}))
    done = _idfra(
        "export", "urscript", str(plan), "--blocks", "printed", "--layout", str(layout),
        "--out", str(tmp_path / "x.script"),
    )  # fmt: skip
    assert done.returncode == 2
    assert (
        done.stderr.strip().splitlines()
        == ["error: layout: no pose for 25x25x25-cuboid_1 (plan block 1 'block')"]
        or "no pose for 25x25x25-cuboid_1" in done.stderr.strip().splitlines()[-1]
    )
    assert "Traceback" not in done.stderr


def test_verify_replays_the_written_program_and_reports_every_block(tmp_path: Path):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(PLAN))
    script = tmp_path / "build.script"
    args = ("export", "urscript", str(plan), "--blocks", "printed", "--out", str(script))
    done = _idfra(*args, "--verify", "--json")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    verify = result["verify"]
    assert verify["success"] is True and verify["problems"] == []
    assert [b["instance"] for b in verify["blocks"]] == ["25x25x50-cuboid_1", "25x25x25-cuboid_1"]
    assert all(b["ok"] and b["error_mm"] < 10 for b in verify["blocks"])
    assert verify["moves"]["guarded_movel"] == result["guarded"] == 4
    assert (
        result["movel"] == verify["moves"]["movel"] and result["movej"] == verify["moves"]["movej"]
    )
    text = _idfra(*args, "--verify")
    assert text.returncode == 0, text.stderr
    lines = text.stdout.strip().splitlines()
    assert len(lines) == 3 and lines[0].startswith("block 0 25x25x50-cuboid_1: ")
    assert lines[-1] == "verified: 2 of 2 blocks within 10 mm and 0.1 rad of the plan"
