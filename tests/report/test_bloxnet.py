"""A Blox-Net run's report, read as HTML text."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from idfra.report import write_report

pytestmark = pytest.mark.slow


def test_bloxnet_report_has_one_card_per_candidate(bloxnet_run: Path, tmp_path: Path):
    summary = json.loads((bloxnet_run / "bloxnet.json").read_text())
    html = write_report(bloxnet_run, tmp_path / "b.html").path.read_text()
    for candidate in summary["candidates"]:
        assert f'id="candidate-{candidate["index"]}"' in html
    assert summary["selection_reason"] in html.replace("&#39;", "'")
