"""Reading the files of one directory (a run or an experiment) confined to it.

Every path followed comes from the caller or from a file inside the directory. A path that
leads outside the directory, through ``..``, an absolute name or a symbolic link, is
treated as absent, as is one that names no regular file. A file that is there but damaged
(not UTF-8, not JSON, not of the expected shape) is one `InputError` naming it.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ConfigDict, ValidationError

from idfra.errors import InputError
from idfra.jsonfile import decode_text, read_json_file

IMAGE_TYPES = {
    ".png": "image/png",
    ".gif": "image/gif",
    ".jpg": "image/jpeg",
    ".jpeg": "image/jpeg",
}

ModelT = TypeVar("ModelT", bound=BaseModel)
RelativePath = str | os.PathLike[str]


def first_problem(exc: ValidationError) -> str:
    """The first of pydantic's complaints, as ``field 'a.b': message``."""
    error = exc.errors()[0]
    field = ".".join(str(part) for part in error["loc"]) or "(top level)"
    return f"field '{field}': {error['msg']}"


class ConfinedDir:
    """One directory's files, read so that nothing outside it is ever opened.

    Args:
        root: the directory (relative to the working directory or absolute).
    """

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def _real_root(self) -> Path:
        return self.root.resolve()

    def find(self, relative: RelativePath | None) -> Path | None:
        """``root / relative`` as given (for messages and links) when it is a regular file
        that lies inside the root once every link is followed; else None."""
        if relative is None or not os.fspath(relative):
            return None
        given = Path(relative)
        if given.is_absolute():
            return None
        path = self.root / given
        try:
            real = path.resolve()
            if not real.is_relative_to(self._real_root()) or not real.is_file():
                return None
        except (OSError, ValueError):  # a name too long, a NUL byte, a link loop
            return None
        return path

    def relative(self, path: Path) -> str | None:
        """``path`` (under the root as given) relative to the root, or None outside it."""
        try:
            return Path(path).relative_to(self.root).as_posix()
        except ValueError:
            return None

    def is_dir(self, relative: RelativePath) -> bool:
        """Whether ``root / relative`` is a directory inside the root (links followed)."""
        given = Path(relative)
        if given.is_absolute():
            return False
        try:
            real = (self.root / given).resolve()
            return real.is_relative_to(self._real_root()) and real.is_dir()
        except (OSError, ValueError):
            return False

    def bytes(self, relative: RelativePath | None) -> bytes | None:
        path = self.find(relative)
        if path is None:
            return None
        try:
            return path.read_bytes()
        except OSError as exc:
            raise InputError(f"{path}: cannot read ({exc.strerror or exc})") from None

    def text(self, relative: RelativePath | None) -> str | None:
        """A UTF-8 text file's content, or None when absent."""
        data = self.bytes(relative)
        if data is None:
            return None
        return decode_text(data, source=str(self.root / Path(os.fspath(relative or ""))))

    def json(self, relative: RelativePath | None) -> Any:
        """A JSON file's value, or None when absent."""
        path = self.find(relative)
        return None if path is None else read_json_file(path)

    def model(self, model: type[ModelT], relative: RelativePath | None, what: str) -> ModelT | None:
        """A JSON file validated as ``model``, or None when absent; a file of another shape
        is an `InputError` saying it is not ``what`` (e.g. "a check report") and why."""
        path = self.find(relative)
        if path is None:
            return None
        try:
            return model.model_validate(read_json_file(path))
        except ValidationError as exc:
            raise InputError(f"{path}: not {what} ({first_problem(exc)})") from None

    def csv_rows(self, relative: RelativePath | None) -> list[list[str]] | None:
        """A CSV file's non-empty rows, or None when absent."""
        text = self.text(relative)
        if text is None:
            return None
        try:
            return [row for row in csv.reader(io.StringIO(text)) if row]
        except csv.Error as exc:
            raise InputError(f"{self.root / Path(os.fspath(relative or ''))}: {exc}") from None

    def image(self, relative: RelativePath | None) -> Path | None:
        """An image file (by its suffix) inside the root, or None."""
        path = self.find(relative)
        if path is None or path.suffix.lower() not in IMAGE_TYPES:
            return None
        return path


class LenientModel(BaseModel):
    """A stored file's model that keeps the keys it does not name (a newer writer's)."""

    model_config = ConfigDict(extra="allow")


class ConfinedStore:
    """The reader of one kind of directory: its root as given, its files confined to it.

    Args:
        root: the directory (relative to the working directory or absolute).
    """

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self.files = ConfinedDir(self.root)

    def required(self, found: ModelT | None, missing: str) -> ModelT:
        """``found``, or an `InputError` of ``missing`` (what the absent file means)."""
        if found is None:
            raise InputError(missing)
        return found


def validated(model: type[ModelT], value: Any, source: str) -> ModelT:
    """``value`` as ``model``; a wrong shape is an `InputError` naming ``source``."""
    try:
        return model.model_validate(value)
    except ValidationError as exc:
        raise InputError(f"{source}: {first_problem(exc)}") from None
