"""Reading a run or experiment directory for the report: JSON files and images.

Every path the report follows comes from a file inside the directory; a path that leads
outside it, or to nothing, is treated as absent rather than followed.
"""

from __future__ import annotations

import base64
import json
import os
from pathlib import Path
from typing import Any

from idfra.errors import InputError

IMAGE_TYPES = {
    ".png": "image/png",
    ".gif": "image/gif",
    ".jpg": "image/jpeg",
    ".jpeg": "image/jpeg",
}


def read_json(path: Path) -> Any:
    """A JSON file's value; a missing or damaged file is bad input naming the file."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None


def read_json_if(path: Path) -> Any:
    """A JSON file's value, or None when the file does not exist."""
    return read_json(path) if path.is_file() else None


def inside(root: Path, relative: str | os.PathLike[str] | None) -> Path | None:
    """``root / relative`` when it is an existing file within ``root``, else None."""
    if not relative:
        return None
    candidate = (root / relative).resolve()
    try:
        candidate.relative_to(root.resolve())
    except ValueError:
        return None
    return candidate if candidate.is_file() else None


class ImageSources:
    """Turns image files into ``src`` values for the page.

    Args:
        root: the directory whose images may be shown (nothing outside it is read).
        page: where the HTML file will be written.
        inline: embed the bytes as data URIs (one self-contained file) instead of linking
            each image by its path relative to the page.
    """

    def __init__(self, root: Path, page: Path, *, inline: bool) -> None:
        self.root = root
        self.page_dir = page.resolve().parent
        self.inline = inline

    def src(self, path: Path | None) -> str | None:
        """The image's ``src``, or None when there is no such image under the root."""
        if path is None:
            return None
        found = inside(self.root, path)
        if found is None or found.suffix.lower() not in IMAGE_TYPES:
            return None
        if not self.inline:
            return Path(os.path.relpath(found, self.page_dir)).as_posix()
        data = base64.b64encode(found.read_bytes()).decode("ascii")
        return f"data:{IMAGE_TYPES[found.suffix.lower()]};base64,{data}"
