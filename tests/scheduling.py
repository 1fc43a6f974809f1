"""How the suite is spread over pytest-xdist workers (``--dist loadgroup``, see conftest.py).

Each test is a unit of its own and goes to whichever worker is free, except the tests of a
file that defines a module-scoped fixture (a real build, a cluster): that file is one unit,
so its fixture is made once. xdist's own ``xdist_group`` mark cannot do this here: it
renames the collected node ids, which pytest 9 no longer lets a plugin do.

The workers also collect the slow tests first (`slow_first`), whole files of one unit
kept together, so the long tests start early and the short ones fill the end of the run
instead of one long test running alone at the end.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import pytest
from xdist.scheduler import LoadScopeScheduling

MODULE_FIXTURE = re.compile(r"""@pytest\.fixture\([^)]*scope\s*=\s*["']module["']""")


@cache
def defines_module_fixture(path: Path) -> bool:
    """Whether the test file at ``path`` defines a module-scoped fixture."""
    try:
        return MODULE_FIXTURE.search(path.read_text(encoding="utf-8")) is not None
    except OSError:
        return False


class FileOrTestScheduling(LoadScopeScheduling):
    """Load scheduling by units: a file with a module-scoped fixture, or a single test."""

    def __init__(self, config: pytest.Config, log: object = None) -> None:
        super().__init__(config, log)  # type: ignore[arg-type]
        self.rootpath = config.rootpath

    def _split_scope(self, nodeid: str) -> str:
        file = nodeid.split("::", 1)[0]
        return file if defines_module_fixture(self.rootpath / file) else nodeid


def unit_file(item: pytest.Item) -> bool:
    return defines_module_fixture(item.path)


def slow_first(items: list[pytest.Item]) -> None:
    """Reorder ``items`` in place: files of one unit first, then the tests marked slow,
    then the rest, each part in collection order (so a file's tests stay together)."""

    def rank(item: pytest.Item) -> int:
        if unit_file(item):
            return 0
        return 1 if item.get_closest_marker("slow") is not None else 2

    items.sort(key=rank)
