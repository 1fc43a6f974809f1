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


@pytest.mark.parametrize(
    ("image", "message"),
    [
        ("images/a\x00b.png", r"pairs\.0\.left\.image: Value error, contains a NUL character"),
        ("images/\ud800.png", r"pairs\.0\.left\.image: Input should be a valid string"),
        ("images/\udcff.png", r"pairs\.0\.left\.image: Input should be a valid string"),
    ],
)
def test_a_nul_or_undecodable_image_path_is_bad_input(pairs_file: Path, image: str, message: str):
    edit_pairs(pairs_file, lambda p: p[0]["left"].update(image=image))
    with pytest.raises(InputError, match=message):
        load_pairs(pairs_file)


@pytest.mark.parametrize("field", ["id", "target"])
def test_a_lone_surrogate_in_a_pair_s_text_is_bad_input(pairs_file: Path, field: str):
    edit_pairs(pairs_file, lambda p: p[2].update({field: "x\ud800"}))
    with pytest.raises(InputError, match=rf"pairs\.2\.{field}"):
        load_pairs(pairs_file)


def test_a_pairs_file_that_is_not_utf8_or_nested_too_deeply_is_bad_input(tmp_path: Path):
    (tmp_path / "p.json").write_bytes(b'{"pairs": "\xff"}')
    with pytest.raises(InputError, match="not UTF-8 text"):
        load_pairs(tmp_path / "p.json")
    (tmp_path / "p.json").write_text("[" * 100_000)
    with pytest.raises(InputError, match="nested too deeply"):
        load_pairs(tmp_path / "p.json")


def make_identical(pairs_file: Path, pair_index: int) -> str:
    """Give pair ``pair_index`` the same picture on both sides; its id."""
    pair = json.loads(pairs_file.read_text())["pairs"][pair_index]
    folder = pairs_file.parent
    (folder / pair["right"]["image"]).write_bytes((folder / pair["left"]["image"]).read_bytes())
    return pair["id"]


def test_a_pair_of_byte_identical_images_is_left_out_unless_allowed(pairs_file: Path):
    same = make_identical(pairs_file, 3)
    served = load_pairs(pairs_file)
    assert served.identical == [same]
    assert [p.id for p in served.pairs] == [
        "giraffe-0",
        "giraffe-1",
        "house-0",
        "shark-0",
        "shark-1",
    ]
    assert len(served.images) == 10
    kept = load_pairs(pairs_file, allow_identical=True)
    assert kept.identical == [same]
    assert len(kept.pairs) == 6 and len(kept.images) == 11  # the shared picture once


def test_a_pairs_file_of_only_identical_pairs_is_bad_input(pairs_file: Path):
    for n in range(6):
        make_identical(pairs_file, n)
    with pytest.raises(InputError, match="every pair shows the same image on both sides"):
        load_pairs(pairs_file)
    assert len(load_pairs(pairs_file, allow_identical=True).pairs) == 6


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda p: p[0]["left"].update(image="../outside.png"),
         "pairs.0.left: the image path '../outside.png' leaves the pairs file's folder"),
        (lambda p: p[1]["right"].update(image="/etc/passwd"),
         "pairs.1.right: the image path '/etc/passwd' must be relative to the pairs file"),
        (lambda p: p[0]["left"].update(image="images/absent.png"),
         "pairs.0.left: cannot read the image 'images/absent.png' (No such file or directory)"),
        (lambda p: p[0]["left"].update(image="pairs.json"),
         "pairs.0.left: 'pairs.json' is not a PNG, JPEG or GIF image"),
        (lambda p: p[2].update(id=p[0]["id"]), "pairs.2: the pair id 'giraffe-0' is used twice"),
        (lambda p: p[0]["right"].update(method=p[0]["left"]["method"]),
         "pairs.0: both sides are 'idfra'; a pair compares two methods"),
    ],
)  # fmt: skip
def test_each_bad_pair_is_named_with_its_side_and_what_is_wrong(
    pairs_file: Path, change, message: str
):
    edit_pairs(pairs_file, change)
    with pytest.raises(InputError) as caught:
        load_pairs(pairs_file)
    assert str(caught.value) == f"{pairs_file}: {message}"


def test_unreadable_or_malformed_pairs_files_are_named_exactly(tmp_path: Path):
    path = tmp_path / "p.json"
    cases = [
        (None, "cannot read the pairs file (No such file or directory)"),
        (b"{\n  x", "not valid JSON (line 2: Expecting property name enclosed in double quotes)"),
        (b"\xff\xfe", "not UTF-8 text (byte 0)"),
        (b'{"pairs": []}', "pairs: List should have at least 1 item after validation, not 0"),
        (b"[]", "(top level): Input should be a valid dictionary or instance of PairsFile"),
    ]
    for content, message in cases:
        if content is not None:
            path.write_bytes(content)
        with pytest.raises(InputError) as caught:
            load_pairs(path)
        assert str(caught.value) == f"{path}: {message}"


def test_a_pair_s_fields_and_images_are_read_as_written(pair_set):
    first = pair_set.pairs[0]
    assert (first.id, first.target, first.run) == ("giraffe-0", "giraffe", 0)
    assert (first.left_method, first.right_method) == ("idfra", "bloxnet")
    flipped = pair_set.pairs[1]
    assert (flipped.id, flipped.run, flipped.left_method) == ("giraffe-1", 1, "bloxnet")
    image = first.left
    assert image.path == (pair_set.source.parent / "images" / "giraffe-0-idfra.png").resolve()
    assert image.media_type == "image/png"
    assert len(image.digest) == 64 and image.key == image.digest[:20] + ".png"
    assert pair_set.images[image.key] == image
    assert len(pair_set.images) == 12 and pair_set.identical == []
    assert pair_set.by_id()["shark-1"] == pair_set.pairs[5]


@pytest.mark.parametrize(
    ("suffix", "media_type"),
    [(".JPG", "image/jpeg"), (".jpeg", "image/jpeg"), (".gif", "image/gif"), (".PNG", "image/png")],
)
def test_images_are_typed_by_their_suffix_in_any_case(
    pairs_file: Path, suffix: str, media_type: str
):
    folder = pairs_file.parent
    (folder / "images" / f"odd{suffix}").write_bytes(b"not really an image")
    edit_pairs(pairs_file, lambda p: p[0]["left"].update(image=f"images/odd{suffix}"))
    image = load_pairs(pairs_file).pairs[0].left
    assert image.media_type == media_type and image.key.endswith(suffix.lower())


def test_a_pair_without_a_run_is_run_0_and_a_long_or_unprintable_id_is_refused(pairs_file: Path):
    edit_pairs(pairs_file, lambda p: p[0].pop("run"))
    assert load_pairs(pairs_file).pairs[0].run == 0
    edit_pairs(pairs_file, lambda p: p[0].update(id="x" * 200))
    assert load_pairs(pairs_file).pairs[0].id == "x" * 200
    edit_pairs(pairs_file, lambda p: p[0].update(id="x" * 201))
    with pytest.raises(InputError, match=r"pairs\.0\.id: String should have at most 200"):
        load_pairs(pairs_file)
    edit_pairs(pairs_file, lambda p: p[0].update(id="a\tb"))
    with pytest.raises(
        InputError, match=r"pairs\.0\.id: Value error, a pair id must be printable text$"
    ):
        load_pairs(pairs_file)


def test_both_sides_images_are_served_by_their_keys(pair_set):
    for pair in pair_set.pairs:
        assert pair_set.images[pair.left.key] == pair.left
        assert pair_set.images[pair.right.key] == pair.right


def test_a_file_of_only_identical_pairs_names_each_of_them(pairs_file: Path):
    for n in (0, 3):
        make_identical(pairs_file, n)
    edit_pairs(pairs_file, lambda p: p.__delitem__(slice(4, None)))  # four pairs left
    for n in (1, 2):
        make_identical(pairs_file, n)
    with pytest.raises(InputError) as caught:
        load_pairs(pairs_file)
    assert str(caught.value) == (
        f"{pairs_file}: every pair shows the same image on both sides (giraffe-0, giraffe-1, "
        "house-0, house-1); --allow-identical serves them anyway"
    )


def test_an_image_path_in_a_link_loop_is_bad_input(pairs_file: Path):
    loop = pairs_file.parent / "images" / "loop.png"
    loop.symlink_to(loop)
    edit_pairs(pairs_file, lambda p: p[0]["left"].update(image="images/loop.png"))
    with pytest.raises(InputError) as caught:
        load_pairs(pairs_file)
    assert str(caught.value).startswith(
        f"{pairs_file}: pairs.0.left: cannot resolve the image path 'images/loop.png' ("
    )
