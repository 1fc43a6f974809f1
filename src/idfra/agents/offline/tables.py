"""The offline designer's data tables: TOML files shipped inside this package."""

from __future__ import annotations

import tomllib
from importlib import resources
from typing import Any


class TableError(ValueError):
    """A data table is missing, not TOML, or not shaped as expected."""


def load_table(file_name: str) -> dict[str, Any]:
    """The parsed contents of one of this package's TOML data files.

    Raises:
        TableError: the file is missing or is not valid TOML.
    """
    source = resources.files(__package__).joinpath(file_name)
    try:
        text = source.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TableError(f"{file_name}: the data file is missing from the package") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise TableError(f"{file_name}: not valid TOML: {exc}") from None
