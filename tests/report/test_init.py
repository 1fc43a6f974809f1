"""Which kind of directory a report is for, and what is not one."""

from __future__ import annotations

from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.report import report_kind


@pytest.mark.parametrize("content", [None, "notes.txt"])
def test_a_directory_that_is_no_run_is_bad_input(tmp_path: Path, content: str | None):
    if content:
        (tmp_path / content).write_text("hello")
    with pytest.raises(InputError, match="not a run directory"):
        report_kind(tmp_path)
    with pytest.raises(InputError, match="no such directory"):
        report_kind(tmp_path / "absent")
