"""The survey tests' fixtures: a pairs file with real images, and the server in a thread."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from idfra.survey import SurveyServer, load_pairs
from idfra.survey.pairs import PairSet
from tests.survey.helpers import ADMIN_TOKEN, write_pairs


@pytest.fixture
def pairs_file(tmp_path: Path) -> Path:
    return write_pairs(tmp_path / "survey")


@pytest.fixture
def pair_set(pairs_file: Path) -> PairSet:
    return load_pairs(pairs_file)


@pytest.fixture
def server(pairs_file: Path, tmp_path: Path) -> Iterator[SurveyServer]:
    with SurveyServer(pairs_file, tmp_path / "votes.sqlite", admin_token=ADMIN_TOKEN) as running:
        yield running
