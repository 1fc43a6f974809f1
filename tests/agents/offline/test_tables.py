"""The package's TOML data tables load from inside the package."""

from __future__ import annotations

import pytest

from idfra.agents.offline.tables import TableError, load_table


def test_the_shipped_tables_load():
    assert "synonyms" in load_table("keywords.toml")
    assert "roles" in load_table("colors.toml")


def test_a_missing_table_is_an_error_naming_it():
    with pytest.raises(TableError, match=r"nothing\.toml"):
        load_table("nothing.toml")
