"""The survey's pairs file (written by the experiment evaluation next to its images):

    {"pairs": [{"id": str, "target": str, "run": int,
                "left": {"method": str, "image": "relative/path.png"},
                "right": {...}}]}

Images are resolved once, here, when the file is loaded; a request only ever names an
opaque image key that maps to one of these files. A pair whose two images are the same bytes
shows a participant one picture twice: it is left out, unless it is asked for.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, field_validator

from idfra.errors import InputError

IMAGE_SUFFIXES = {
    ".png": "image/png",
    ".jpg": "image/jpeg",
    ".jpeg": "image/jpeg",
    ".gif": "image/gif",
}
IMAGE_KEY_CHARS = 20  # hex digits of the content hash that names an image in URLs


def _no_nul(value: str) -> str:
    """Text that can reach a file system and SQLite (pydantic itself refuses lone
    surrogates: text that is not Unicode)."""
    if "\x00" in value:
        raise ValueError("contains a NUL character")
    return value


Text = Annotated[str, AfterValidator(_no_nul)]


class Side(BaseModel):
    model_config = ConfigDict(extra="ignore")

    method: Text = Field(min_length=1)
    image: Text = Field(min_length=1)


class PairEntry(BaseModel):
    model_config = ConfigDict(extra="ignore")

    id: Text = Field(min_length=1, max_length=200)
    target: Text = Field(min_length=1)
    run: int = 0
    left: Side
    right: Side

    @field_validator("id")
    @classmethod
    def _printable(cls, value: str) -> str:
        if not value.isprintable():
            raise ValueError("a pair id must be printable text")
        return value


class PairsFile(BaseModel):
    model_config = ConfigDict(extra="ignore")

    pairs: list[PairEntry] = Field(min_length=1)


@dataclass(frozen=True)
class Image:
    key: str  # what URLs name
    path: Path
    media_type: str
    digest: str  # SHA-256 of the file's bytes


@dataclass(frozen=True)
class Pair:
    id: str
    target: str
    run: int
    left_method: str
    right_method: str
    left: Image
    right: Image


@dataclass(frozen=True)
class PairSet:
    """The pairs in file order and their images by key."""

    source: Path
    pairs: list[Pair]
    images: dict[str, Image]
    identical: list[str] = field(default_factory=list)  # pairs showing one image twice

    def by_id(self) -> dict[str, Pair]:
        return {pair.id: pair for pair in self.pairs}


def _image(folder: Path, relative: str, where: str) -> Image:
    candidate = Path(relative)
    if candidate.is_absolute():
        raise InputError(f"{where}: the image path {relative!r} must be relative to the pairs file")
    try:
        path = (folder / candidate).resolve()
    except (OSError, RuntimeError) as exc:  # a symbolic-link loop
        raise InputError(f"{where}: cannot resolve the image path {relative!r} ({exc})") from None
    if not path.is_relative_to(folder.resolve()):
        raise InputError(f"{where}: the image path {relative!r} leaves the pairs file's folder")
    media_type = IMAGE_SUFFIXES.get(path.suffix.lower())
    if media_type is None:
        raise InputError(f"{where}: {relative!r} is not a PNG, JPEG or GIF image")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"{where}: cannot read the image {relative!r} ({exc.strerror})") from None
    digest = hashlib.sha256(data).hexdigest()
    key = digest[:IMAGE_KEY_CHARS] + path.suffix.lower()
    return Image(key=key, path=path, media_type=media_type, digest=digest)


def load_pairs(path: Path, *, allow_identical: bool = False) -> PairSet:
    """Read and check a pairs file: ids unique, two different methods, images present.

    A pair whose two images are byte-identical is named in ``identical``; it is left out of
    ``pairs`` unless ``allow_identical``.
    """
    try:
        raw = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"{path}: cannot read the pairs file ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    except RecursionError:
        raise InputError(f"{path}: not a pairs file (JSON nested too deeply)") from None
    try:
        parsed = PairsFile.model_validate(raw)
    except ValidationError as exc:
        error = exc.errors()[0]
        where = ".".join(str(p) for p in error["loc"]) or "(top level)"
        raise InputError(f"{path}: {where}: {error['msg']}") from None
    folder = Path(path).parent
    pairs: list[Pair] = []
    images: dict[str, Image] = {}
    identical: list[str] = []
    seen: set[str] = set()
    for n, entry in enumerate(parsed.pairs):
        where = f"{path}: pairs.{n}"
        if entry.id in seen:
            raise InputError(f"{where}: the pair id {entry.id!r} is used twice")
        seen.add(entry.id)
        if entry.left.method == entry.right.method:
            raise InputError(
                f"{where}: both sides are {entry.left.method!r}; a pair compares two methods"
            )
        left = _image(folder, entry.left.image, f"{where}.left")
        right = _image(folder, entry.right.image, f"{where}.right")
        if left.digest == right.digest:
            identical.append(entry.id)
            if not allow_identical:
                continue
        images[left.key] = left
        images[right.key] = right
        pairs.append(
            Pair(
                entry.id,
                entry.target,
                entry.run,
                entry.left.method,
                entry.right.method,
                left,
                right,
            )
        )
    if not pairs:
        raise InputError(
            f"{path}: every pair shows the same image on both sides "
            f"({', '.join(identical)}); --allow-identical serves them anyway"
        )
    return PairSet(source=Path(path), pairs=pairs, images=images, identical=identical)
