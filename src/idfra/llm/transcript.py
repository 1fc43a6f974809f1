"""The run's model transcript: one JSON line per call in `<run_dir>/llm/calls.jsonl`.

Images are stored once under `llm/images/<sha256>.<ext>` and referenced by that path, relative
to the run directory, so the transcript stays readable and small (DESIGN §6).
"""

from __future__ import annotations

import json
import threading
import warnings
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from pydantic import BaseModel, Field

from idfra.llm.messages import EXTENSION_BY_MIME, ImageRef, Message, map_images
from idfra.llm.secrets import REDACTED, Redactor
from idfra.llm.usage import ResponseFormatKind
from idfra.storage import append_text, write_bytes_atomic

LLM_DIR = "llm"
TRANSCRIPT_FILE = "calls.jsonl"
IMAGES_DIR = "images"
__all__ = ["REDACTED", "CallUsage", "Transcript", "TranscriptEntry", "read_transcript"]


class CallUsage(BaseModel):
    """Tokens and cost of one call."""

    input_tokens: int = 0
    output_tokens: int = 0
    cost_usd: float = 0.0
    price_known: bool = True


class TranscriptEntry(BaseModel):
    """One line of `calls.jsonl`."""

    time: str = Field(default_factory=lambda: datetime.now(UTC).isoformat(timespec="milliseconds"))
    stage: str
    model: str
    served_model: str | None = None  # the model name the server reported
    temperature: float
    temperature_sent: bool = True  # False where the server refused a temperature
    sample_key: str | None = None
    attempt: int  # 1 for the first answer, 2 and 3 for re-asks
    response_format: ResponseFormatKind
    messages: list[Message]  # as sent, images replaced by file references
    response: str | None = None
    finish_reason: str | None = None
    ok: bool
    error: str | None = None
    usage: CallUsage = Field(default_factory=CallUsage)
    images_sent: int = 0
    latency_s: float = 0.0
    http_retries: int = 0
    cached: bool = False
    cache_key: str | None = None


class Transcript:
    """Appends `TranscriptEntry` lines; safe to share between threads.

    Args:
        run_dir: The run directory; the transcript lives in `run_dir/llm/`.
        redact: Strings (secrets) that must never reach the file; each is replaced on write.
    """

    def __init__(self, run_dir: Path, *, redact: Sequence[str] | Redactor = ()) -> None:
        self.run_dir = Path(run_dir)
        self.directory = self.run_dir / LLM_DIR
        self.path = self.directory / TRANSCRIPT_FILE
        self.images_directory = self.directory / IMAGES_DIR
        self._redactor = redact if isinstance(redact, Redactor) else Redactor(redact)
        self._lock = threading.Lock()

    def record(self, entry: TranscriptEntry) -> None:
        """Append one line."""
        line = self._redactor.text(json.dumps(entry.model_dump(mode="json"), ensure_ascii=False))
        with self._lock:
            append_text(self.path, line + "\n")

    def externalize(self, messages: Sequence[Mapping[str, Any]]) -> list[Message]:
        """`messages` with each image saved once and replaced by its relative file path."""
        return map_images(messages, self._image_reference)

    def _image_reference(self, ref: ImageRef) -> dict[str, Any]:
        extension = EXTENSION_BY_MIME.get(ref.mime, "bin")
        path = self.images_directory / f"{ref.sha256}.{extension}"
        if not path.exists():
            write_bytes_atomic(path, ref.data)
        reference = {"file": path.relative_to(self.run_dir).as_posix(), "sha256": ref.sha256}
        if ref.detail is not None:
            reference["detail"] = ref.detail
        return {"type": "image_url", "image_url": reference}


def read_transcript(run_dir: Path) -> list[dict[str, Any]]:
    """Every complete line of a run's transcript.

    A line cut by a crash (mid-JSON or mid-character) is skipped with a warning.
    """
    path = Path(run_dir) / LLM_DIR / TRANSCRIPT_FILE
    if not path.exists():
        return []
    entries: list[dict[str, Any]] = []
    for number, raw in enumerate(path.read_bytes().splitlines(), start=1):
        if not raw.strip():
            continue
        try:
            entry = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, ValueError, RecursionError):
            entry = None
        if not isinstance(entry, dict):
            warnings.warn(f"{path}: line {number} is not a complete entry; skipped", stacklevel=2)
            continue
        entries.append(entry)
    return entries
