"""The one way tests run the ``idfra`` command line: ``python -m idfra ARGS`` in a fresh process.

The child never inherits a model configuration from the shell that runs the tests: every
``OPENAI_*`` and ``IDFRA_*`` variable is removed, and only what a test passes in ``env`` is set.
The one exception is ``IDFRA_LESSONS``, which the test session points at a temporary file so
that no child reads or writes the user's lessons database.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from collections.abc import Iterator, Mapping
from typing import Any

MODEL_ENV_PREFIXES = ("OPENAI_", "IDFRA_")
KEPT_ENV = frozenset({"IDFRA_LESSONS"})  # where lessons go: the session's temporary file
DEFAULT_TIMEOUT_S = 120.0


def is_model_env(name: str) -> bool:
    """True for the variables that configure a model server or idfra itself."""
    return name.startswith(MODEL_ENV_PREFIXES) and name not in KEPT_ENV


def clean_env(env: Mapping[str, str] | None = None) -> dict[str, str]:
    """This process's environment without model variables, plus ``env``."""
    base = {k: v for k, v in os.environ.items() if not is_model_env(k)}
    return {**base, **(env or {})}


def idfra_command(*args: str) -> list[str]:
    return [sys.executable, "-m", "idfra", *args]


def idfra(
    *args: str,
    env: Mapping[str, str] | None = None,
    timeout: float = DEFAULT_TIMEOUT_S,
    cwd: str | os.PathLike[str] | None = None,
) -> subprocess.CompletedProcess[str]:
    """Run ``idfra ARGS`` to the end (bounded by ``timeout``) and capture its output; in
    ``cwd`` when given, as a user would from that directory with relative paths."""
    return subprocess.run(
        idfra_command(*args),
        capture_output=True,
        text=True,
        timeout=timeout,
        env=clean_env(env),
        cwd=cwd,
    )


def idfra_popen(
    *args: str, env: Mapping[str, str] | None = None, **kwargs: Any
) -> subprocess.Popen[str]:
    """Start ``idfra ARGS`` with piped output; finish it with `finish`."""
    return subprocess.Popen(
        idfra_command(*args),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=clean_env(env),
        **kwargs,
    )


def finish(proc: subprocess.Popen[str], timeout: float = 600) -> tuple[int, str, str]:
    """Wait for a started ``idfra`` (bounded), returning its exit code, stdout and stderr."""
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise
    return proc.returncode, out, err


@contextlib.contextmanager
def _model_free_environ(env: Mapping[str, str] | None) -> Iterator[None]:
    saved = dict(os.environ)
    for name in [k for k in os.environ if is_model_env(k)]:
        del os.environ[name]
    os.environ.update(env or {})
    try:
        yield
    finally:
        os.environ.clear()
        os.environ.update(saved)


def idfra_in_process(
    *args: str, env: Mapping[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """The CLI's entry point run in this process (fast), as the shell would see it.

    For commands that start no simulator; the environment is cleaned as for `idfra`.
    """
    from idfra.cli import main

    saved_argv = sys.argv
    sys.argv = ["idfra", *args]
    out, err = io.StringIO(), io.StringIO()
    code: int | str | None = 0
    try:
        with (
            _model_free_environ(env),
            contextlib.redirect_stdout(out),
            contextlib.redirect_stderr(err),
        ):
            main()
    except SystemExit as exc:
        code = exc.code
    finally:
        sys.argv = saved_argv
    rc = code if isinstance(code, int) else (0 if code is None else 1)
    return subprocess.CompletedProcess(list(args), rc, out.getvalue(), err.getvalue())
