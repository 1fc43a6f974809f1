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
    assert "<td>97.5</td>" in html  # Table II from its CSV
    assert "test fixture: a failed task" in html
    links = re.findall(r'class="run-report" href="([^"]+)"', html)
    assert sorted(links) == [
        "runs/bloxnet/giraffe/0/report.html",
        "runs/idfra/giraffe/0/report.html",
    ]
    assert sorted(result.run_reports) == sorted(experiment_dir / link for link in links)
    run_html = (experiment_dir / links[1]).read_text()
    assert srcs(run_html) and all(not s.startswith("data:") for s in srcs(run_html))
