"""An experiment's report as a user runs it: relative paths, the gallery, the header, and
damaged or hostile experiment directories (small hand-made experiments; no simulator)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from tests.cli_runner import idfra_in_process
from tests.report.tiny import TARGETS, png, tiny_experiment, tiny_run, write_json


def report(*args: str) -> str:
    done = idfra_in_process("report", *args)
    assert done.returncode == 0, done.stderr
    return done.stderr


@pytest.fixture
def exp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A tiny experiment in the working directory, named by the relative path ``exp``."""
    tiny_experiment(tmp_path / "exp")
    monkeypatch.chdir(tmp_path)
    return Path("exp")


def html_of(exp: Path) -> str:
    return (exp / "report.html").read_text()


def test_a_relative_experiment_directory_shows_fig5_the_gallery_and_run_reports(exp: Path):
    assert "and 4 run reports" in report(str(exp))
    html = html_of(exp)
    assert len(re.findall(r'<img src="data:image/png;base64,[^"]+" alt="Fig. 5', html)) == 1
    links = re.findall(r'class="run-report" href="([^"]+)"', html)
    assert sorted(links) == sorted(
        f"runs/{m}/{t}/0/report.html" for m in ("idfra", "bloxnet") for t in TARGETS
    )
    for link in links:
        run_html = (exp / link).read_text()
        assert re.findall(r'<img src="([^"]+)"', run_html), link
        for src in re.findall(r'<img src="([^"]+)"', run_html):
            assert (exp / link).parent.joinpath(src).is_file(), src


def gallery(html: str) -> dict[str, list[tuple[str, str, str]]]:
    """Per target: (method, link, alt) of each design shown, in page order."""
    section = html.split('<section id="gallery">')[1].split("</section>")[0]
    shown: dict[str, list[tuple[str, str, str]]] = {}
    for part in section.split('<h3 class="gallery-target">')[1:]:
        target = part.split("</h3>")[0]
        shown[target] = re.findall(
            r'<td class="design" data-method="([^"]+)"><a href="([^"]+)"><img src="data:image/png'
            r';base64,[^"]+" alt="([^"]+)"',
            part,
        )
    return shown


def test_the_gallery_puts_both_methods_designs_of_each_target_side_by_side(exp: Path):
    report(str(exp))
    assert gallery(html_of(exp)) == {
        target: [
            ("idfra", f"runs/idfra/{target}/0/report.html",
             f"IDfRA's selected design of {target}, run 0"),
            ("bloxnet", f"runs/bloxnet/{target}/0/report.html",
             f"Blox-Net's selected design of {target}, run 0"),
        ]
        for target in TARGETS
    }  # fmt: skip


def test_a_design_without_its_fitted_render_says_so(exp: Path):
    evaluation = exp / "results" / "evaluation.json"
    data = json.loads(evaluation.read_text())
    data["renders"] = [r for r in data["renders"] if r["method"] != "bloxnet"]
    evaluation.write_text(json.dumps(data))
    report(str(exp))
    html = html_of(exp)
    assert [len(v) for v in gallery(html).values()] == [1, 1]
    assert html.count("(no fitted render: evaluate the experiment)") == len(TARGETS)


def facts(html: str) -> dict[str, str]:
    header = html.split('<dl class="facts">')[1].split("</dl>")[0]
    return dict(re.findall(r"<dt>([^<]+)</dt><dd>([^<]*)</dd>", header))


def test_the_header_names_targets_and_shows_the_model_only_where_one_was_used(
    tmp_path: Path,
):
    offline = tiny_experiment(tmp_path / "offline")
    report(str(offline))
    shown = facts((offline / "report.html").read_text())
    assert shown["targets"] == "giraffe, zebra"
    assert shown["methods"] == "IDfRA, Blox-Net"
    assert shown["agent"] == "offline" and "model" not in shown
    assert "gpt-4o" not in (offline / "report.html").read_text()
    llm = tiny_experiment(tmp_path / "llm", agent="llm")
    report(str(llm))
    shown = facts((llm / "report.html").read_text())
    assert (shown["agent"], shown["model"]) == ("llm", "gpt-4o")


def test_no_markdown_syntax_reaches_the_page(exp: Path):
    report(str(exp))
    html = html_of(exp)
    table2 = html.split('<section id="table2">')[1].split("</section>")[0]
    assert "**" not in html and "|---" not in html
    assert "<td><strong>mean</strong></td>" in table2
    assert "<td>giraffe</td>" in table2


# --- hostile paths -----------------------------------------------------------------------
SECRET = "secret-outside-the-experiment"


def test_a_results_file_linked_from_outside_is_absent(exp: Path):
    outside = Path("outside.md").absolute()
    outside.write_text(f"| {SECRET} |\n|---|\n| x |\n")
    (exp / "results" / "table1.md").unlink()
    (exp / "results" / "table1.md").symlink_to(outside)
    report(str(exp))
    html = html_of(exp)
    assert SECRET not in html and "no Table I in the results" in html
    assert "results/table1.md or table1.csv" in html  # listed as not there yet


@pytest.mark.parametrize(
    ("run_dir", "link"),
    [
        ("javascript:alert(1)", "javascript%3Aalert%281%29/report.html"),
        ('q" onclick="alert(1)', "q%22%20onclick%3D%22alert%281%29/report.html"),
        ("../outside", None),
        ("/tmp", None),
    ],
)
def test_a_task_run_dir_becomes_a_quoted_relative_link_or_nothing(
    exp: Path, run_dir: str, link: str | None
):
    record = json.loads((exp / "experiment.json").read_text())
    record["tasks"][0]["run_dir"] = run_dir
    (exp / "experiment.json").write_text(json.dumps(record))
    if link is not None:
        tiny_run(exp / run_dir)
    else:
        tiny_run(exp / ".." / "outside")
    report(str(exp))
    html = html_of(exp)
    links = re.findall(r'class="run-report" href="([^"]+)"', html)
    assert len(links) == (4 if link else 3)
    assert (link in links) if link else all(not h.startswith(("..", "/")) for h in links)
    assert "javascript:" not in html.split("<script")[0]
    assert 'onclick="' not in html


# --- damaged files -----------------------------------------------------------------------
DAMAGES: dict[str, tuple[str, bytes | object]] = {
    "experiment.json a list": ("experiment.json", []),
    "experiment.json tasks text": ("experiment.json", {"spec": {}, "tasks": "x"}),
    "experiment.json a task without a method": (
        "experiment.json",
        {"spec": {}, "tasks": [{"target": "giraffe", "run_dir": "runs/x"}]},
    ),
    "table1.md only a rule": ("results/table1.md", b"|---|\n"),
    "table1.md not UTF-8": ("results/table1.md", b"| a |\n|---|\n| \xff |\n"),
    "table2.csv not UTF-8": ("results/table2.csv", b"a,b\n\xfe,1\n"),
    "summary.json fig5 of text": ("results/summary.json", {"fig5": {"mean": "high"}}),
    "summary.json a list": ("results/summary.json", []),
    "evaluation.json renders text": ("results/evaluation.json", {"renders": "all"}),
    "evaluation.json a render without its image": (
        "results/evaluation.json",
        {"renders": [{"method": "idfra", "target": "giraffe", "run": 0}]},
    ),
}


@pytest.mark.parametrize("case", DAMAGES)
def test_a_damaged_experiment_file_is_one_line_naming_it_and_exit_2(exp: Path, case: str):
    name, content = DAMAGES[case]
    if name == "results/table2.csv":
        (exp / "results" / "table2.md").unlink()
    path = exp / name
    path.write_bytes(content if isinstance(content, bytes) else json.dumps(content).encode())
    done = idfra_in_process("report", str(exp))
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert lines[0].startswith(f"error: exp/{name}"), lines[0]


@pytest.mark.parametrize(
    ("name", "content"),
    [
        ("bloxnet.json", {"target": "z", "blockset": "giraffe", "agent": "offline",
                          "candidates": "many"}),
        ("bloxnet.json", {"target": "z", "blockset": "giraffe", "agent": "offline",
                          "candidates": [{"index": "first"}]}),
        ("candidates/00/rating.json", []),
        ("candidates/00/check.json", {"ok": "yes"}),
        ("candidates/00/plan.json", b"\xff"),
    ],
)  # fmt: skip
def test_a_damaged_bloxnet_file_is_one_line_naming_it_and_exit_2(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, content: object
):
    from tests.experiment.helpers import bloxnet_run

    bloxnet_run(tmp_path / "bx", "zebra", "giraffe")
    write_json(tmp_path / "bx" / "candidates" / "00" / "rating.json", {"rated": False})
    path = tmp_path / "bx" / name
    path.write_bytes(content if isinstance(content, bytes) else json.dumps(content).encode())
    monkeypatch.chdir(tmp_path)
    done = idfra_in_process("report", "bx")
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert lines[0].startswith(f"error: bx/{name}"), lines[0]


def test_a_relative_bloxnet_run_shows_each_candidates_render(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    from tests.experiment.helpers import bloxnet_run

    bloxnet_run(tmp_path / "bx", "zebra", "giraffe")
    png(tmp_path / "bx" / "candidates" / "00" / "render.png")
    monkeypatch.chdir(tmp_path)
    report("bx")
    html = (tmp_path / "bx" / "report.html").read_text()
    assert re.findall(r'<img src="data:image/png;base64,[^"]+" alt="([^"]+)"', html) == [
        "render of candidate 0"
    ]
