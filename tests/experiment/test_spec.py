"""The spec: targets resolve to block sets, and every bad key or value names the key."""

from __future__ import annotations

from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.experiment import check_model_access, load_spec, parse_spec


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
    assert load_spec(path).iterations.manual_file == tmp_path / "verdicts.csv"
