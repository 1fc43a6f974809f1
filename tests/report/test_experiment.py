"""An experiment's report, read as HTML text."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from idfra.report import write_report

pytestmark = pytest.mark.slow


def srcs(html: str) -> list[str]:
    return re.findall(r'<img[^>]* src="([^"]*)"', html)


def test_experiment_report_shows_tables_tasks_and_links_run_reports(experiment_dir: Path):
    result = write_report(experiment_dir)
    html = result.path.read_text()
    assert result.kind == "experiment" and result.path == experiment_dir / "report.html"
    assert "<td>Blox-Net</td>" in html and "<td>33.3</td>" in html  # Table I from its Markdown
    assert "<td>97.50</td>" in html and "<td>97.5</td>" not in html  # Table II: its Markdown
    assert "<td><strong>mean</strong></td>" in html and "**" not in html
    assert "test fixture: a failed task" in html
    links = re.findall(r'class="run-report" href="([^"]+)"', html)
    assert sorted(links) == [
        "runs/bloxnet/giraffe/0/report.html",
        "runs/idfra/giraffe/0/report.html",
    ]
    assert sorted(result.run_reports) == sorted(experiment_dir / link for link in links)
    run_html = (experiment_dir / links[1]).read_text()
    assert srcs(run_html) and all(not s.startswith("data:") for s in srcs(run_html))
    assert all((experiment_dir / links[1]).parent.joinpath(s).is_file() for s in srcs(run_html))
    assert len(re.findall(r'alt="Fig. 5', html)) == 1
    gallery = html.split('<section id="gallery">')[1].split("</section>")[0]
    assert re.findall(r'data-method="(\w+)"><a href="([^"]+)"><img', gallery) == [
        ("idfra", "runs/idfra/giraffe/0/report.html"),
        ("bloxnet", "runs/bloxnet/giraffe/0/report.html"),
    ]
    header = html.split("</header>")[0]
    assert "<dt>targets</dt><dd>giraffe</dd>" in header
    assert "gpt-4o" not in html  # an offline experiment used no model
