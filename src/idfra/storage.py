"""Run files on disk: atomic, private and (where it matters) durable writes.

A reader never sees half a file and a crash never leaves one. Every file a run writes is
readable by its owner only (0600, folders 0700) unless the process was made shareable
(``--shareable``, for runs meant to be published). ``durable=True`` also fsyncs the file and
its folder, for the files whose presence decides what a resume trusts.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from idfra.errors import InputError

RUNS_ROOT = Path("runs")
PRIVATE_FILE_MODE = 0o600
PRIVATE_DIR_MODE = 0o700
SHARED_FILE_MODE = 0o644
SHARED_DIR_MODE = 0o755
MAX_DIR_SUFFIX = 1000  # `name-2` ... `name-1000`, then give up


class _Sharing:
    """Whether the files this process writes may be read by others (process-wide, like umask)."""

    shareable = False


def set_shareable(shareable: bool) -> None:
    """Make later writes world-readable (True) or owner-only (False, the default)."""
    _Sharing.shareable = shareable


def file_mode() -> int:
    return SHARED_FILE_MODE if _Sharing.shareable else PRIVATE_FILE_MODE


def dir_mode() -> int:
    return SHARED_DIR_MODE if _Sharing.shareable else PRIVATE_DIR_MODE


def slugify(text: str, fallback: str = "run") -> str:
    """A file-name-safe form of a target name ("Taj Mahal's" -> "taj-mahal-s")."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or fallback


def default_run_dir(name: str, kind: str | None = None) -> Path:
    """``runs/<utc-time>[-<kind>]-<slug>`` (DESIGN §6)."""
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    middle = f"-{kind}" if kind else ""
    return RUNS_ROOT / f"{stamp}{middle}-{slugify(name)}"


def make_dirs(path: Path) -> None:
    """Create `path` and its missing parents, each with the run's folder mode.

    Raises:
        InputError: a file stands where a folder must be, or the folder cannot be made.
    """
    path = Path(path)
    missing: list[Path] = []
    while not path.is_dir():
        missing.append(path)
        if path.parent == path:
            break
        path = path.parent
    for folder in reversed(missing):
        try:
            folder.mkdir(mode=dir_mode())
        except FileExistsError:
            if not folder.is_dir():
                raise InputError(f"{folder}: is a file, not a folder") from None
        except OSError as exc:
            raise InputError(f"{folder}: cannot create the folder ({exc.strerror})") from None


def create_new_dir(path: Path) -> Path:
    """Create a folder no one else has: `path`, else `path-2`, `path-3`, ... (atomic mkdir).

    Two runs started in the same second get two folders, never one shared.

    Raises:
        InputError: the folder cannot be created, or every suffix is taken.
    """
    path = Path(path)
    make_dirs(path.parent)
    for number in range(1, MAX_DIR_SUFFIX + 1):
        candidate = path if number == 1 else path.with_name(f"{path.name}-{number}")
        try:
            candidate.mkdir(mode=dir_mode())
        except FileExistsError:
            continue
        except OSError as exc:
            raise InputError(f"{candidate}: cannot create the folder ({exc.strerror})") from None
        return candidate
    raise InputError(f"{path}: this name and {MAX_DIR_SUFFIX - 1} suffixed ones are all taken")


def clear_dir(path: Path) -> None:
    """Empty the folder `path` (created if missing), so no file of an earlier attempt stays."""
    path = Path(path)
    if path.is_dir():
        for child in path.iterdir():
            if child.is_dir() and not child.is_symlink():
                shutil.rmtree(child)
            else:
                child.unlink()
    else:
        make_dirs(path)


def write_bytes_atomic(path: Path, data: bytes, *, durable: bool = False) -> None:
    """Write `data` to `path` through a temporary file and a rename.

    Args:
        durable: fsync the file before the rename and the folder after it, so the file
            survives a power cut once this returns.
    """
    path = Path(path)
    make_dirs(path.parent)
    if path.is_dir():
        raise InputError(f"{path}: is a folder, not a file")
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            os.fchmod(handle.fileno(), file_mode())
            handle.write(data)
            if durable:
                handle.flush()
                os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    if durable:
        fsync_dir(path.parent)


def write_json_atomic(path: Path, value: Any, *, durable: bool = False) -> None:
    text = json.dumps(value, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    write_bytes_atomic(path, text.encode("utf-8"), durable=durable)


def append_text(path: Path, text: str) -> None:
    """Append `text` to `path`, creating it (and its folders) with the run's modes."""
    path = Path(path)
    make_dirs(path.parent)
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, file_mode())
    with os.fdopen(fd, "a", encoding="utf-8") as handle:
        handle.write(text)


def fsync_dir(path: Path) -> None:
    """Make a rename or a new file in `path` durable (a no-op where folders cannot be opened)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
