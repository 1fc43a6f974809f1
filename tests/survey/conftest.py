"""The survey tests' fixtures: a pairs file with real images, and the server in a thread."""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator
from contextlib import ExitStack
from pathlib import Path

import pytest

from idfra.survey import SurveyServer, load_pairs
from idfra.survey.pairs import PairSet
from idfra.survey.settings import ServeSettings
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


@pytest.fixture
def make_server(pairs_file: Path, tmp_path: Path) -> Iterator[Callable[..., SurveyServer]]:
    """Start a server with other settings (``ServeSettings`` fields); stopped at the end."""
    started = itertools.count()
    with ExitStack() as stack:

        def start(**settings: object) -> SurveyServer:
            db = tmp_path / f"votes-{next(started)}.sqlite"
            return stack.enter_context(
                SurveyServer(
                    pairs_file, db, admin_token=ADMIN_TOKEN, settings=ServeSettings(**settings)
                )
            )

        yield start
