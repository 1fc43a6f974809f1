"""Images for the page: only files inside the directory, inlined or linked."""

from __future__ import annotations

import base64
from pathlib import Path

from idfra.report.files import ImageSources, inside

PNG = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg=="
)


def test_a_path_that_leaves_the_root_or_names_nothing_is_absent(tmp_path: Path):
    root = tmp_path / "run"
    (root / "it").mkdir(parents=True)
    (root / "it" / "a.png").write_bytes(PNG)
    (tmp_path / "outside.png").write_bytes(PNG)
    assert inside(root, "it/a.png") == (root / "it" / "a.png").resolve()
    assert inside(root, "../outside.png") is None
    assert inside(root, str(tmp_path / "outside.png")) is None
    assert inside(root, "it/none.png") is None
    assert inside(root, "it") is None
    assert inside(root, None) is None


def test_inline_sources_are_data_uris_and_linked_ones_are_relative(tmp_path: Path):
    root = tmp_path / "run"
    (root / "it").mkdir(parents=True)
    (root / "it" / "a.png").write_bytes(PNG)
    (root / "notes.txt").write_text("not an image")
    inline = ImageSources(root, tmp_path / "elsewhere" / "r.html", inline=True)
    assert inline.src(root / "it" / "a.png") == "data:image/png;base64," + base64.b64encode(
        PNG
    ).decode("ascii")
    assert inline.src(root / "notes.txt") is None
    linked = ImageSources(root, root / "report.html", inline=False)
    assert linked.src(root / "it" / "a.png") == "it/a.png"
    assert ImageSources(root, tmp_path / "r.html", inline=False).src(root / "it" / "a.png") == (
        "run/it/a.png"
    )
