"""Images and links for a report page, from files of the directory it reports on.

Every path comes from a file inside the directory and is looked up through its store's
`ConfinedDir`: a path leading outside, or to nothing, is absent. A link written into the
page is a relative path, percent-quoted, so no file content can make it a URL of another
scheme (``javascript:``) or break out of the attribute.
"""

from __future__ import annotations

import base64
import os
from pathlib import Path
from urllib.parse import quote

from idfra.confined import IMAGE_TYPES, ConfinedDir, RelativePath

__all__ = ["IMAGE_TYPES", "ImageSources", "relative_link"]


def relative_link(page: Path, target: Path) -> str:
    """The href of ``target`` on the page written to ``page``: relative and quoted."""
    relative = os.path.relpath(os.path.abspath(target), os.path.abspath(page.parent))
    return quote(Path(relative).as_posix())


class ImageSources:
    """Turns image files of a directory into ``src`` values for the page.

    Args:
        files: the directory whose images may be shown (nothing outside it is read).
        page: where the HTML file will be written.
        inline: embed the bytes as data URIs (one self-contained file) instead of linking
            each image by its path relative to the page.
    """

    def __init__(self, files: ConfinedDir, page: Path, *, inline: bool) -> None:
        self.files = files
        self.page = page
        self.inline = inline

    def src(self, relative: RelativePath | None) -> str | None:
        """The ``src`` of the image at ``relative`` (to the directory), or None when there
        is no such image in it."""
        found = self.files.image(relative)
        if found is None:
            return None
        if not self.inline:
            return relative_link(self.page, found)
        data = self.files.bytes(relative) or b""
        encoded = base64.b64encode(data).decode("ascii")
        return f"data:{IMAGE_TYPES[found.suffix.lower()]};base64,{encoded}"
