"""Content-addressed answers of one run: `<run_dir>/llm/cache/<sha256>.json`.

The key covers everything that shapes an answer: model, stage, temperature, the messages
(images by content hash), the response format asked for and the caller's `sample_key`. A resumed
run reuses its directory and replays; a new run starts empty and samples afresh.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from idfra.llm.messages import ImageRef, map_images
from idfra.llm.secrets import Redactor
from idfra.llm.transcript import LLM_DIR
from idfra.llm.usage import ResponseFormatKind
from idfra.storage import write_bytes_atomic

CACHE_DIR = "cache"
KEY_VERSION = 1  # bump when the key's recipe changes


class CachedAnswer(BaseModel):
    """What a replay needs of a server's answer."""

    text: str
    finish_reason: str | None = None
    served_model: str | None = None
    input_tokens: int = 0
    output_tokens: int = 0


def cache_key(
    *,
    model: str,
    stage: str,
    temperature: float,
    messages: Sequence[Mapping[str, Any]],
    response_format: ResponseFormatKind,
    sample_key: str | None,
    max_tokens: int | None = None,
) -> str:
    """The sha256 (hex) naming one request's answer."""
    material = {
        "v": KEY_VERSION,
        "model": model,
        "stage": stage,
        "temperature": temperature,
        "messages": map_images(messages, _hashed_image),
        "response_format": response_format,
        "sample_key": sample_key,
        "max_tokens": max_tokens,
    }
    canonical = json.dumps(material, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


class ResponseCache:
    """Stores and replays answers under `run_dir/llm/cache/`.

    Args:
        run_dir: The run directory.
        redactor: Secrets to blank out of an answer before it is stored (a server may echo
            the key it was sent).
    """

    def __init__(self, run_dir: Path, *, redactor: Redactor | None = None) -> None:
        self.directory = Path(run_dir) / LLM_DIR / CACHE_DIR
        self._redactor = redactor or Redactor()

    def get(self, key: str) -> CachedAnswer | None:
        """The stored answer, or None (also for an unreadable entry, which is then resampled)."""
        path = self.directory / f"{key}.json"
        try:
            return CachedAnswer.model_validate_json(path.read_bytes())
        except (OSError, ValidationError):
            return None

    def put(self, key: str, answer: CachedAnswer) -> None:
        """Store an answer atomically, secrets redacted."""
        text = self._redactor.text(answer.model_dump_json())
        write_bytes_atomic(self.directory / f"{key}.json", text.encode("utf-8"))


def _hashed_image(ref: ImageRef) -> dict[str, Any]:
    return {"type": "image_url", "image_url": {"sha256": ref.sha256, "detail": ref.detail}}
