"""The spec: targets resolve to block sets, and every bad key or value names the key."""

from __future__ import annotations

import codecs
import json
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.experiment import check_model_access, load_spec, parse_spec
from idfra.experiment.record import spec_json
from idfra.experiment.runner import prepare_record


def test_a_target_alone_finds_its_paper_block_set_and_a_table_names_its_own():
    spec = parse_spec({"targets": ["taj mahal", {"target": "Zebra", "blocks": "giraffe"}]})
    assert [(e.target, e.blocks) for e in spec.target_entries()] == [
        ("taj mahal", "tajmahal"),
        ("Zebra", "giraffe"),
    ]


@pytest.mark.parametrize(
    ("spec", "key", "words"),
    [
        ({"runz": 3}, "runz", "unknown key"),
        ({"bloxnet": {"candidate": 3}}, "bloxnet.candidate", "unknown key"),
        ({"runs": 0}, "runs", "greater than or equal to 1"),
        ({"bloxnet": {"candidates": 0}}, "bloxnet.candidates", "greater than or equal to 1"),
        ({"agent": "gpt"}, "agent", "'llm' or 'offline'"),
        ({"methods": ["idfra", "magic"]}, "methods[1]", "'idfra' or 'bloxnet'"),
        ({"targets": ["giraffe", "unicorn"]}, "targets[1]", "unknown target 'unicorn'"),
        (
            {"targets": [{"target": "Zebra", "blocks": "nope"}]},
            "targets[0].blocks",
            "unknown block set",
        ),
        ({"targets": [{"target": "Zebra"}]}, "targets[0]", ""),
        ({"recognition": {"n": [5, 500]}}, "recognition.n[1]", "N = 500 needs 499 distractors"),
        ({"recognition": {"n": [1]}}, "recognition.n", "at least 2"),
        ({"iterations": {"judge": "coin"}}, "iterations.judge", "manual:FILE.csv"),
        ({"feasibility": {"targets": ["Unicorn"]}}, "feasibility.targets[0]", "not one of"),
        ({"max_concurrent_requests": 0}, "max_concurrent_requests", "greater than or equal"),
    ],
)
def test_each_spec_error_names_its_key(spec: dict, key: str, words: str):
    with pytest.raises(InputError) as caught:
        parse_spec(spec, source="exp.toml")
    message = str(caught.value)
    assert message.startswith(f"exp.toml: {key}"), message
    assert words in message
    assert "\n" not in message


def test_llm_agent_without_key_or_base_url_is_refused_naming_agent():
    spec = parse_spec({"agent": "llm"})
    with pytest.raises(InputError, match=r"^agent: \"llm\" needs a model server"):
        check_model_access(spec, env={})
    check_model_access(spec, env={"OPENAI_API_KEY": "sk-x"})
    check_model_access(parse_spec({"agent": "llm", "base_url": "http://127.0.0.1:1/v1"}), env={})
    check_model_access(parse_spec({"agent": "offline"}), env={})


def test_spec_file_errors_name_the_file_and_a_manual_judge_is_found_beside_it(tmp_path: Path):
    path = tmp_path / "exp.toml"
    path.write_text('runs = "three"\n')
    with pytest.raises(InputError, match=r"exp\.toml: runs: "):
        load_spec(path)
    path.write_text("runs = [\n")
    with pytest.raises(InputError, match=r"not valid TOML"):
        load_spec(path)
    path.write_text('[iterations]\njudge = "manual:verdicts.csv"\n')
    (tmp_path / "verdicts.csv").write_text("target,run,i,j,winner\n")
    assert load_spec(path).iterations.manual_file == tmp_path / "verdicts.csv"


@pytest.mark.parametrize(
    ("data", "words"),
    [
        (b'name = "caf\xe9"\n', "not UTF-8 text (byte 0xe9 at offset 11)"),
        (
            codecs.BOM_UTF16_LE + 'name = "x"\n'.encode("utf-16-le"),
            "the file is UTF-16 text; save it as UTF-8",
        ),
        (
            'name = "x"\n'.encode("utf-16-be"),
            "a NUL byte at offset 0, so not UTF-8 text (UTF-16 without a BOM?)",
        ),
        (b"seed = " + b"[" * 5000 + b"]" * 5000 + b"\n", "not valid TOML (nested too deeply)"),
        (b"x = " + b"{a = " * 5000 + b"1" + b"}" * 5000, "not valid TOML (nested too deeply)"),
        (b"seed = " + b"9" * 5000 + b"\n", "a number with 5000 digits is too long"),
        (b"seed = 1" + b"_0" * 300 + b"\n", "a number with 601 digits is too long"),
    ],
)
def test_a_damaged_spec_file_is_one_line_naming_the_file(tmp_path: Path, data, words):
    path = tmp_path / "exp.toml"
    path.write_bytes(data)
    with pytest.raises(InputError) as caught:
        load_spec(path)
    message = str(caught.value)
    assert message == f"{path}: {words}"


@pytest.mark.parametrize("seed", [-1, 2**32, 2**63])
def test_a_seed_outside_0_to_2_pow_32_is_refused_naming_seed(seed: int):
    with pytest.raises(InputError) as caught:
        parse_spec({"seed": seed}, source="exp.toml")
    assert str(caught.value) == f"exp.toml: seed: must be at least 0 and below 2**32, got {seed}"


@pytest.mark.parametrize("seed", [0, 1, 2**32 - 1])
def test_a_seed_in_0_to_2_pow_32_is_kept(seed: int):
    assert parse_spec({"seed": seed}).seed == seed


@pytest.mark.parametrize(
    ("spec", "key", "shown"),
    [
        ({"base_url": "file:///etc/passwd"}, "base_url", "'file:///etc/passwd'"),
        ({"base_url": "ftp://host/v1"}, "base_url", "'ftp://host/v1'"),
        ({"base_url": "127.0.0.1:8000/v1"}, "base_url", "'127.0.0.1:8000/v1'"),
        ({"recognition": {"base_url": "javascript:alert(1)"}}, "recognition.base_url", None),
        ({"base_url": "gopher://u:secret@h/"}, "base_url", "'gopher://u:[redacted]@h/'"),
    ],
)
def test_a_base_url_that_is_not_http_is_refused_naming_its_key(spec, key, shown):
    with pytest.raises(InputError) as caught:
        parse_spec({"agent": "llm", **spec}, source="exp.toml")
    message = str(caught.value)
    assert message.startswith(f"exp.toml: {key}: must be an http:// or https:// URL, got ")
    if shown is not None:
        assert message.endswith(shown)
    assert "secret" not in message


def test_http_and_https_base_urls_are_kept():
    spec = parse_spec(
        {"base_url": "http://127.0.0.1:8000/v1", "recognition": {"base_url": "https://h/v1"}}
    )
    assert (spec.base_url, spec.evaluator_base_url) == ("http://127.0.0.1:8000/v1", "https://h/v1")


SMALL_SET = {"cube": {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 25},
                      "number_available": 3}}  # fmt: skip
RELATIVE = """
targets = [{target = "tower", blocks = "sets/small.json"}, "giraffe"]
runs = 1
agent = "offline"
[recognition]
n = [5]
[iterations]
judge = "manual:verdicts.csv"
"""


HEADER = "target,run,i,j,winner\n"


def _relative_spec(folder: Path) -> Path:
    (folder / "sets").mkdir(parents=True)
    (folder / "sets" / "small.json").write_text(json.dumps(SMALL_SET))
    (folder / "verdicts.csv").write_text("target,run,i,j,winner\ntower,0,0,1,equal\n")
    path = folder / "exp.toml"
    path.write_text(RELATIVE)
    return path


def test_relative_paths_are_read_from_the_spec_folder_whatever_the_working_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    spec_folder = tmp_path / "specs"
    _relative_spec(spec_folder)
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    spec = load_spec(Path("../specs/exp.toml"))
    assert [e.blocks for e in spec.target_entries()] == [
        str((spec_folder / "sets" / "small.json").resolve()),
        "giraffe",
    ]
    assert spec.iterations.manual_file == (spec_folder / "verdicts.csv").resolve()
    monkeypatch.chdir(spec_folder)
    again = load_spec(Path("exp.toml"))
    assert spec_json(again) == spec_json(spec)
    # resuming from another directory: the stored spec is the same, so the record continues
    root = tmp_path / "exp"
    root.mkdir()
    from idfra.experiment.record import save_record

    save_record(root, prepare_record(spec, root))
    monkeypatch.chdir(tmp_path)
    assert len(prepare_record(load_spec(Path("specs/exp.toml")), root).tasks) == 4


def test_a_relative_block_set_file_missing_beside_the_spec_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    path = _relative_spec(tmp_path / "specs")
    (tmp_path / "sets").mkdir()
    (tmp_path / "sets" / "other.json").write_text(json.dumps(SMALL_SET))
    path.write_text(RELATIVE.replace("sets/small.json", "sets/other.json"))
    monkeypatch.chdir(tmp_path)  # the file is here, not beside the spec
    with pytest.raises(InputError) as caught:
        load_spec(path)
    folder = (tmp_path / "specs").resolve()
    assert str(caught.value) == (
        f"{path}: targets[0].blocks: no block set file 'sets/other.json' "
        f"(relative paths are read from {folder})"
    )


@pytest.mark.parametrize(
    ("verdicts", "words"),
    [
        (None, "iterations.judge: cannot read {file} (No such file or directory)"),
        ("target,run,i,winner\ntower,0,0,equal\n", "{file}: needs the columns " + HEADER[:-1]),
        (HEADER + "tower,zero,0,1,equal\n", "{file}:2: run, i and j must be integers"),
        (HEADER + "tower,0,0,1,3\n", "{file}:2: winner must be 0, 1 or equal, got '3'"),
        (HEADER.encode() + b"caf\xe9,0,0,1,1\n", "{file}: not UTF-8 text (byte 0xe9 at offset 25)"),
    ],
)  # fmt: skip
def test_a_manual_verdicts_file_is_checked_when_the_spec_is_read(tmp_path: Path, verdicts, words):
    path = _relative_spec(tmp_path)
    file = (tmp_path / "verdicts.csv").resolve()
    if verdicts is None:
        file.unlink()
    elif isinstance(verdicts, bytes):
        file.write_bytes(verdicts)
    else:
        file.write_text(verdicts)
    with pytest.raises(InputError) as caught:
        load_spec(path)
    assert str(caught.value) == words.format(file=file)
