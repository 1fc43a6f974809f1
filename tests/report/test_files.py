"""Images and links for the page: only files inside the directory, inlined or linked."""

from __future__ import annotations

import base64
from pathlib import Path

import pytest

from idfra.confined import ConfinedDir
from idfra.report.files import ImageSources, relative_link

PNG = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg=="
)


@pytest.fixture
def run(tmp_path: Path) -> Path:
    root = tmp_path / "run"
    (root / "it").mkdir(parents=True)
    (root / "it" / "a.png").write_bytes(PNG)
    (root / "notes.txt").write_text("not an image")
    (tmp_path / "outside.png").write_bytes(PNG)
    (root / "it" / "link.png").symlink_to(tmp_path / "outside.png")
    (root / "it" / "inner.png").symlink_to(root / "it" / "a.png")
    return root


def test_a_path_that_leaves_the_root_or_names_nothing_is_absent(run: Path, tmp_path: Path):
    files = ConfinedDir(run)
    assert files.find("it/a.png") == run / "it" / "a.png"
    assert files.find("it/../it/a.png") == run / "it" / "../it/a.png"
    assert files.find("it/inner.png") == run / "it" / "inner.png"  # a link that stays inside
    assert files.find("../outside.png") is None
    assert files.find("it/link.png") is None  # a link that leads out
    assert files.find(str(tmp_path / "outside.png")) is None  # absolute: never followed
    assert files.find(str(run / "it" / "a.png")) is None
    assert files.find("it/none.png") is None
    assert files.find("it") is None
    assert files.find("a\0b") is None
    assert files.find(None) is None and files.find("") is None


def test_the_same_files_are_found_from_a_relative_root(
    run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    monkeypatch.chdir(tmp_path)
    files = ConfinedDir(Path("run"))
    assert files.find("it/a.png") == Path("run/it/a.png")
    assert files.find("it/link.png") is None
    assert ImageSources(files, Path("run/report.html"), inline=False).src("it/a.png") == "it/a.png"


def test_inline_sources_are_data_uris_and_linked_ones_are_relative(run: Path, tmp_path: Path):
    files = ConfinedDir(run)
    inline = ImageSources(files, tmp_path / "elsewhere" / "r.html", inline=True)
    assert inline.src("it/a.png") == "data:image/png;base64," + base64.b64encode(PNG).decode(
        "ascii"
    )
    assert inline.src("notes.txt") is None
    assert inline.src("it/link.png") is None
    linked = ImageSources(files, run / "report.html", inline=False)
    assert linked.src("it/a.png") == "it/a.png"
    assert ImageSources(files, tmp_path / "r.html", inline=False).src("it/a.png") == "run/it/a.png"


def test_links_are_relative_and_quoted(tmp_path: Path):
    page = tmp_path / "exp" / "report.html"
    assert relative_link(page, tmp_path / "exp" / "runs" / "a b" / "r.html") == "runs/a%20b/r.html"
    assert relative_link(page, tmp_path / "exp" / "javascript:x" / "r.html") == (
        "javascript%3Ax/r.html"
    )
    assert relative_link(page, tmp_path / "exp" / 'q"><b' / "r.html") == "q%22%3E%3Cb/r.html"
