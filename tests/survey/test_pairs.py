"""The pairs file's checks: each mistake is bad input naming what is wrong."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.survey import load_pairs


def edit_pairs(pairs_file: Path, change) -> Path:
    data = json.loads(pairs_file.read_text())
    change(data["pairs"])
    pairs_file.write_text(json.dumps(data))
    return pairs_file


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda p: p[0]["left"].update(image="../outside.png"), "leaves the pairs file's folder"),
        (lambda p: p[0]["left"].update(image="/etc/passwd"), "must be relative"),
        (lambda p: p[0]["left"].update(image="images/absent.png"), "cannot read the image"),
        (lambda p: p[0]["left"].update(image="pairs.json"), "not a PNG, JPEG or GIF"),
        (lambda p: p[1].update(id=p[0]["id"]), "used twice"),
        (lambda p: p[0]["right"].update(method=p[0]["left"]["method"]), "compares two methods"),
        (lambda p: p[0].pop("target"), r"pairs\.0\.target"),
        (lambda p: p.clear(), "pairs"),
    ],
)
def test_bad_pairs_files_say_what_is_wrong(pairs_file: Path, change, message: str):
    edit_pairs(pairs_file, change)
    with pytest.raises(InputError, match=message):
        load_pairs(pairs_file)


def test_unreadable_pairs_file_is_bad_input(tmp_path: Path):
    with pytest.raises(InputError, match="cannot read the pairs file"):
        load_pairs(tmp_path / "absent.json")
    (tmp_path / "p.json").write_text("{")
    with pytest.raises(InputError, match="not valid JSON"):
        load_pairs(tmp_path / "p.json")


def test_images_are_keyed_by_content_not_by_path(pair_set):
    keys = {p.left.key for p in pair_set.pairs} | {p.right.key for p in pair_set.pairs}
    assert len(keys) == 2 * len(pair_set.pairs)
    assert all("/" not in key and "idfra" not in key and "bloxnet" not in key for key in keys)
    assert set(pair_set.images) == keys
