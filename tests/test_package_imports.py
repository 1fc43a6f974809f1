"""Every module of the `idfra` package imports on its own, first, in a fresh interpreter.

An import cycle only breaks when the module inside the cycle is imported before the others,
so each module gets its own interpreter (in parallel, to keep this quick).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import idfra
from tests.cli_runner import clean_env

IMPORT_TIMEOUT_S = 120
# `python -m idfra` runs the command line when imported: a script, not a module to import
SCRIPT_MODULES = {"idfra.__main__"}


def package_modules() -> list[str]:
    """Dotted names of every module and subpackage under the installed `idfra`."""
    root = Path(idfra.__file__).parent
    names = []
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names.append(".".join(parts))
    return [name for name in names if name not in SCRIPT_MODULES]


def import_alone(module: str, cwd: str) -> str | None:
    """None if ``import module`` succeeds in a fresh interpreter, else its error's last lines."""
    done = subprocess.run(
        [sys.executable, "-c", f"import {module}"],
        capture_output=True,
        text=True,
        timeout=IMPORT_TIMEOUT_S,
        env=clean_env(),
        cwd=cwd,
    )
    if done.returncode == 0:
        return None
    tail = "\n    ".join(done.stderr.strip().splitlines()[-3:])
    return f"{module} (exit {done.returncode}):\n    {tail}"


def test_the_walk_finds_the_package_layers() -> None:
    modules = package_modules()
    assert {"idfra", "idfra.cli", "idfra.cli.app", "idfra.sim.robot", "idfra.llm.client"} <= set(
        modules
    )
    assert "idfra.__main__" not in modules


def test_every_module_imports_alone_in_a_fresh_interpreter() -> None:
    modules = package_modules()
    with tempfile.TemporaryDirectory() as cwd, ThreadPoolExecutor(os.cpu_count() or 2) as pool:
        failures = [f for f in pool.map(lambda m: import_alone(m, cwd), modules) if f]
    assert not failures, "modules that do not import on their own:\n" + "\n".join(failures)
