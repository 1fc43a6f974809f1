"""Atomic file writes: a reader never sees half a file, a crash never leaves one."""

from __future__ import annotations

import json
import os
import re
import tempfile
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

RUNS_ROOT = Path("runs")


def slugify(text: str, fallback: str = "run") -> str:
    """A file-name-safe form of a target name ("Taj Mahal's" -> "taj-mahal-s")."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or fallback


def default_run_dir(name: str, kind: str | None = None) -> Path:
    """``runs/<utc-time>[-<kind>]-<slug>`` (DESIGN §6)."""
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    middle = f"-{kind}" if kind else ""
    return RUNS_ROOT / f"{stamp}{middle}-{slugify(name)}"


def write_bytes_atomic(path: Path, data: bytes) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json_atomic(path: Path, value: Any) -> None:
    text = json.dumps(value, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    write_bytes_atomic(path, text.encode("utf-8"))
