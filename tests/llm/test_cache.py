"""The response cache: keys that see what shapes an answer, and replay from disk."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from idfra.llm.cache import CachedAnswer, ResponseCache, cache_key
from idfra.llm.messages import system_message, user_message


def _image(value: int) -> np.ndarray:
    return np.full((8, 8, 3), value, dtype=np.uint8)


def _key(**change: Any) -> str:
    args: dict[str, Any] = {
        "model": "gpt-4o",
        "stage": "judge",
        "temperature": 0.4,
        "messages": [system_message("you judge"), user_message("look", [_image(10)])],
        "response_format": "json_schema",
        "sample_key": None,
        "max_tokens": None,
    }
    args.update(change)
    return cache_key(**args)


def test_the_key_is_a_stable_sha256() -> None:
    key = _key()
    assert key == _key() and len(key) == 64 and int(key, 16) >= 0


@pytest.mark.parametrize(
    "change",
    [
        {"model": "gpt-4o-mini"},
        {"stage": "replan.replan"},
        {"temperature": 0.5},
        {"response_format": "json_object"},
        {"sample_key": "iteration-1"},
        {"max_tokens": 100},
        {"messages": [system_message("you judge"), user_message("look", [_image(11)])]},
        {"messages": [system_message("you judge"), user_message("see", [_image(10)])]},
    ],
)
def test_anything_that_shapes_the_answer_changes_the_key(change: dict[str, Any]) -> None:
    assert _key(**change) != _key()


def test_a_stored_answer_replays_and_a_missing_one_is_none(tmp_path: Path) -> None:
    cache = ResponseCache(tmp_path)
    answer = CachedAnswer(text='{"ok": true}', finish_reason="stop", input_tokens=12)
    assert cache.get(_key()) is None
    cache.put(_key(), answer)
    assert ResponseCache(tmp_path).get(_key()) == answer
    assert (tmp_path / "llm" / "cache" / f"{_key()}.json").is_file()


@pytest.mark.parametrize("content", [b"", b"not json", b'{"text": 3}', b"\xff\xfe"])
def test_an_unreadable_entry_is_a_miss_to_resample(tmp_path: Path, content: bytes) -> None:
    cache = ResponseCache(tmp_path)
    cache.directory.mkdir(parents=True)
    (cache.directory / f"{_key()}.json").write_bytes(content)
    assert cache.get(_key()) is None
