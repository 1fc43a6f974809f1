"""A Blox-Net run's report, read as HTML text."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from idfra.report import write_report

pytestmark = pytest.mark.slow


def test_bloxnet_report_has_one_card_and_one_render_per_candidate(
    bloxnet_run: Path, tmp_path: Path
):
    summary = json.loads((bloxnet_run / "bloxnet.json").read_text())
    assert [c["index"] for c in summary["candidates"]] == [0, 1, 2]  # --candidates 3
    html = write_report(bloxnet_run, tmp_path / "b.html").path.read_text()
    assert re.findall(r'<article class="card[^"]*" id="candidate-(\d+)"', html) == ["0", "1", "2"]
    renders = re.findall(r'src="data:image/png;base64,[^"]+" alt="render of candidate (\d+)"', html)
    assert renders == ["0", "1", "2"]
    assert summary["selection_reason"] in html.replace("&#39;", "'")
