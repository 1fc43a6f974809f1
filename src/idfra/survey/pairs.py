"""The survey's pairs file (written by the experiment evaluation next to its images):

    {"pairs": [{"id": str, "target": str, "run": int,
                "left": {"method": str, "image": "relative/path.png"},
                "right": {...}}]}

Images are resolved once, here, when the file is loaded; a request only ever names an
opaque image key that maps to one of these files.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from idfra.errors import InputError

IMAGE_SUFFIXES = {
    ".png": "image/png",
    ".jpg": "image/jpeg",
    ".jpeg": "image/jpeg",
    ".gif": "image/gif",
}
IMAGE_KEY_CHARS = 20  # hex digits of the content hash that names an image in URLs


class Side(BaseModel):
    model_config = ConfigDict(extra="ignore")

    method: str = Field(min_length=1)
    image: str = Field(min_length=1)


class PairEntry(BaseModel):
    model_config = ConfigDict(extra="ignore")

    id: str = Field(min_length=1, max_length=200)
    target: str = Field(min_length=1)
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

    def by_id(self) -> dict[str, Pair]:
        return {pair.id: pair for pair in self.pairs}


def _image(folder: Path, relative: str, where: str) -> Image:
    candidate = Path(relative)
    if candidate.is_absolute():
        raise InputError(f"{where}: the image path {relative!r} must be relative to the pairs file")
    path = (folder / candidate).resolve()
    if not path.is_relative_to(folder.resolve()):
        raise InputError(f"{where}: the image path {relative!r} leaves the pairs file's folder")
    media_type = IMAGE_SUFFIXES.get(path.suffix.lower())
    if media_type is None:
        raise InputError(f"{where}: {relative!r} is not a PNG, JPEG or GIF image")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"{where}: cannot read the image {relative!r} ({exc.strerror})") from None
    key = hashlib.sha256(data).hexdigest()[:IMAGE_KEY_CHARS] + path.suffix.lower()
    return Image(key=key, path=path, media_type=media_type)


def load_pairs(path: Path) -> PairSet:
    """Read and check a pairs file: ids unique, two different methods, images present."""
    try:
        raw = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"{path}: cannot read the pairs file ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    try:
        parsed = PairsFile.model_validate(raw)
    except ValidationError as exc:
        error = exc.errors()[0]
        where = ".".join(str(p) for p in error["loc"]) or "(top level)"
        raise InputError(f"{path}: {where}: {error['msg']}") from None
    folder = Path(path).parent
    pairs: list[Pair] = []
    images: dict[str, Image] = {}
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
    return PairSet(source=Path(path), pairs=pairs, images=images)
