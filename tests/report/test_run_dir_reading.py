"""`idfra report` as a user runs it: from the working directory, with relative paths, on
run directories that are damaged or hostile (small hand-made runs; no simulator)."""

from __future__ import annotations

import base64
import hashlib
import json
import re
import shutil
from pathlib import Path

import pytest

from tests.cli_runner import idfra_in_process
from tests.report.tiny import (
    BLOCKS,
    IMAGES_PER_ITERATION,
    ITERATIONS,
    KEYFRAMES,
    SELECTED,
    VIEWS,
    tiny_run,
)


def images(html: str) -> dict[str, int]:
    """The page's images by what they show (their alt text)."""
    alts = re.findall(r'<img[^>]* alt="([^"]*)"', html)
    kinds = {"render": 0, "gif": 0, "keyframe": 0, "view": 0}
    for alt in alts:
        if alt.startswith("render of iteration"):
            kinds["render"] += 1
        elif alt.startswith("the robot building"):
            kinds["gif"] += 1
        elif alt.startswith("keyframe"):
            kinds["keyframe"] += 1
        elif alt.startswith("final ") and alt.endswith(" view"):
            kinds["view"] += 1
    assert sum(kinds.values()) == len(alts), alts
    return kinds


EVERY_IMAGE = {
    "render": ITERATIONS,
    "gif": ITERATIONS,
    "keyframe": ITERATIONS * KEYFRAMES,
    "view": ITERATIONS * len(VIEWS),
}


def report(*args: str) -> str:
    done = idfra_in_process("report", *args)
    assert done.returncode == 0, done.stderr
    return done.stderr


@pytest.mark.parametrize(
    ("cwd", "arg"), [(".", "run"), (".", "./run"), ("sub", "../run"), ("sub", "../sub/../run")]
)
def test_a_relative_run_directory_from_any_working_directory_shows_every_image(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, cwd: str, arg: str
):
    tiny_run(tmp_path / "run")
    (tmp_path / "sub").mkdir()
    monkeypatch.chdir(tmp_path / cwd)
    assert f"wrote {Path(arg) / 'report.html'} (run report)" in report(arg)
    html = (tmp_path / "run" / "report.html").read_text()
    assert images(html) == EVERY_IMAGE
    assert sum(EVERY_IMAGE.values()) == ITERATIONS * IMAGES_PER_ITERATION
    assert len(re.findall(r'src="data:image/gif;base64,', html)) == ITERATIONS


def test_an_absolute_path_and_out_elsewhere_give_the_same_images(tmp_path: Path):
    run = tiny_run(tmp_path / "run")
    report(str(run), "--out", str(tmp_path / "elsewhere" / "r.html"))
    assert images((tmp_path / "elsewhere" / "r.html").read_text()) == EVERY_IMAGE


# --- confinement ---------------------------------------------------------------------------
SECRET = "secret-outside-the-run"


def _outside(tmp_path: Path, name: str, content: bytes) -> Path:
    path = tmp_path / "outside" / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(content)
    return path


def test_files_linked_from_outside_the_run_are_absent(tmp_path: Path):
    run = tiny_run(tmp_path / "run")
    folder = run / "iterations" / "00"
    feedback = _outside(tmp_path, "feedback.json", json.dumps({"resemblance": SECRET}).encode())
    (folder / "feedback.json").unlink()
    (folder / "feedback.json").symlink_to(feedback)
    keyframe = _outside(tmp_path, "k.png", (folder / "keyframes" / "00_block00.png").read_bytes())
    (folder / "keyframes" / "00_block00.png").unlink()
    (folder / "keyframes" / "00_block00.png").symlink_to(keyframe)
    meta = json.loads((folder / "iteration.json").read_text())
    meta["render"] = "../" + str(keyframe.relative_to(tmp_path))  # up and out with ..
    (folder / "iteration.json").write_text(json.dumps(meta))
    report(str(run))
    html = (run / "report.html").read_text()
    assert SECRET not in html
    assert html.count('<p class="hint">no feedback</p>') == 1
    assert images(html) == {**EVERY_IMAGE, "render": ITERATIONS - 1, "keyframe": 2 * KEYFRAMES - 1}


def test_an_absolute_keyframe_path_in_execution_json_is_absent(tmp_path: Path):
    run = tiny_run(tmp_path / "run")
    path = run / "iterations" / "01" / "execution.json"
    execution = json.loads(path.read_text())
    outside = _outside(tmp_path, "k.png", (run / "iterations/01/render.png").read_bytes())
    execution["keyframes"][0] = str(outside)
    path.write_text(json.dumps(execution))
    report(str(run))
    counts = images((run / "report.html").read_text())
    assert counts == {**EVERY_IMAGE, "keyframe": 2 * KEYFRAMES - 1}


# --- damaged files: one line naming the file, exit 2 -----------------------------------------
NOT_UTF8 = b'{"blocks": "\xff\xfe"}'
DAMAGES: dict[str, tuple[str, bytes | object]] = {
    "iteration.json is a list": ("iterations/00/iteration.json", []),
    "iteration.json index is text": ("iterations/00/iteration.json", {"index": "zero"}),
    "iteration.json render a number": ("iterations/00/iteration.json", {"index": 0, "render": 5}),
    "iteration.json figures of text": (
        "iterations/01/iteration.json",
        {"index": 1, "extras": {"figures": {"seconds": {"total": "long"}}}},
    ),
    "iteration.json of another folder": ("iterations/01/iteration.json", {"index": 0}),
    "check.json of wrong types": ("iterations/00/check.json", {"ok": "maybe", "blocks": 3}),
    "check.json is a list": ("iterations/01/check.json", []),
    "check.json nested 5000 deep": ("iterations/00/check.json", b"[" * 5000 + b"]" * 5000),
    "plan.json not UTF-8": ("iterations/00/plan.json", NOT_UTF8),
    "plan.json UTF-16": ("iterations/00/plan.json", "{}".encode("utf-16")),
    "plan.json without blocks": ("iterations/01/plan.json", {"target": "giraffe"}),
    "plan.json missing": ("iterations/01/plan.json", None),
    "execution.json events not objects": ("iterations/00/execution.json", "events=[1, 2]"),
    "execution.json views a list": ("iterations/00/execution.json", "views=[]"),
    "execution.json keyframes a number": ("iterations/01/execution.json", "keyframes=5"),
    "execution.json gif a number": ("iterations/01/execution.json", "gif=7"),
    "feedback.json a list": ("iterations/00/feedback.json", []),
    "feedback.json suggestions a number": ("iterations/00/feedback.json", {"suggestions": 5}),
    "run.json a list": ("run.json", []),
    "run.json usage text": ("run.json", 'usage="free"'),
    "run.json seed of 5000 digits": ("run.json", b'{"seed": ' + b"9" * 5000 + b"}"),
    "selection.json iteration text": ("selection.json", {"iteration": "last"}),
    "selection.json bracket text": ("selection.json", {"iteration": 1, "bracket": "x"}),
    "config.json a list": ("config.json", []),
    "config.json not JSON": ("config.json", b"{target: giraffe"),
}


def _damage(run: Path, name: str, content: bytes | object) -> None:
    path = run / name
    if content is None:
        path.unlink()
    elif isinstance(content, bytes):
        path.write_bytes(content)
    elif isinstance(content, str):  # "key=JSON": one field of the real file replaced
        key, value = content.split("=", 1)
        data = json.loads(path.read_text())
        data[key] = json.loads(value)
        path.write_text(json.dumps(data))
    else:
        path.write_text(json.dumps(content))


@pytest.mark.parametrize("case", DAMAGES)
def test_a_damaged_run_file_is_one_line_naming_it_and_exit_2(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, case: str
):
    name, content = DAMAGES[case]
    tiny_run(tmp_path / "run")
    _damage(tmp_path / "run", name, content)
    monkeypatch.chdir(tmp_path)
    done = idfra_in_process("report", "run")
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    shown = name if content is not None else str(Path(name).parent)
    assert lines[0].startswith(f"error: run/{shown}"), lines[0]
    assert not (tmp_path / "run" / "report.html").exists()


def test_an_unfinished_run_shows_the_iterations_it_has(tmp_path: Path):
    run = tiny_run(tmp_path / "run")
    for name in ("run.json", "selection.json", "final_plan.json"):
        (run / name).unlink()
    (run / "iterations" / "01" / "iteration.json").unlink()
    report(str(run))
    html = (run / "report.html").read_text()
    assert images(html) == {k: v // ITERATIONS for k, v in EVERY_IMAGE.items()}
    assert "No selection yet" in html


# --- the selection and its numbering ---------------------------------------------------------
def test_the_selected_iteration_reads_the_same_in_run_json_folders_and_the_report(
    tmp_path: Path,
):
    run = tiny_run(tmp_path / "run")
    summary = json.loads((run / "run.json").read_text())
    assert summary["selected_iteration"] == SELECTED
    assert (run / "iterations" / f"{SELECTED:02d}" / "iteration.json").is_file()
    report(str(run))
    html = (run / "report.html").read_text()
    assert f'Selected: <a href="#iteration-{SELECTED}">iteration {SELECTED}</a>.' in html
    assert re.findall(r'class="card selected" id="iteration-(\d+)"', html) == [str(SELECTED)]
    assert re.findall(r"<h3>Iteration (\d+)", html) == [str(i) for i in range(ITERATIONS)]


# --- the page's Content-Security-Policy -------------------------------------------------------
def _sha256(text: str) -> str:
    return "'sha256-" + base64.b64encode(hashlib.sha256(text.encode()).digest()).decode() + "'"


def csp_of(html: str) -> dict[str, list[str]]:
    content = re.search(r'http-equiv="Content-Security-Policy" content="([^"]*)"', html)
    assert content is not None
    policy = content.group(1).replace("&#39;", "'")
    return {d.split()[0]: d.split()[1:] for d in policy.split(";") if d.strip()}


def test_the_policy_names_the_hash_of_every_script_and_allows_nothing_inline(tmp_path: Path):
    run = tiny_run(tmp_path / "run")
    report(str(run))
    html = (run / "report.html").read_text()
    policy = csp_of(html)
    scripts = re.findall(r"<script>(.*?)</script>", html, re.S)
    assert len(scripts) == 2 and "OrbitControls" in scripts[0] and "scene-data" in scripts[1]
    assert policy["script-src"] == [_sha256(s) for s in scripts]
    [style] = re.findall(r"<style>(.*?)</style>", html, re.S)
    assert policy["style-src"] == [_sha256(style)]
    assert "'unsafe-inline'" not in html and ' style="' not in html
    assert policy["default-src"] == ["'none'"]


def test_a_page_without_the_viewer_allows_no_script(tmp_path: Path):
    run = tiny_run(tmp_path / "run")
    shutil.rmtree(run / "iterations")
    report(str(run))
    html = (run / "report.html").read_text()
    assert csp_of(html)["script-src"] == ["'none'"]
    assert "<script>" not in html and "No plan to show." in html


def test_blocks_of_the_plan_reach_the_viewer(tmp_path: Path):
    run = tiny_run(tmp_path / "run")
    report(str(run))
    html = (run / "report.html").read_text()
    data = re.search(r'id="scene-data">(.*?)</script>', html, re.S)
    assert data is not None
    scenes = json.loads(data.group(1))
    assert scenes["default"] == SELECTED
    assert [len(s["blocks"]) for s in scenes["scenes"]] == [BLOCKS] * ITERATIONS
