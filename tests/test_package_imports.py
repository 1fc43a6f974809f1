"""Every module of the `idfra` package imports on its own, first, in a fresh interpreter.

An import cycle only breaks when the module inside the cycle is imported before the others,
so each module is imported in a process of its own in which no `idfra` module was imported
yet. Starting ~180 interpreters that each import numpy, scipy, pydantic and openai again
costs minutes of CPU, and those libraries take no part in `idfra`'s cycles: one interpreter
(``tests/import_alone.py``) imports the libraries that the package's modules import at module
level, then forks one child per module, and each child imports its module first.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import idfra
from tests import import_alone
from tests.cli_runner import clean_env

# the one interpreter, for every module; each child is bounded by its own alarm
ALL_IMPORTS_TIMEOUT_S = 240
# `python -m idfra` runs the command line when imported: a script, not a module to import
SCRIPT_MODULES = {"idfra.__main__"}


def package_root() -> Path:
    return Path(idfra.__file__).parent


def package_modules() -> list[str]:
    """Dotted names of every module and subpackage under the installed `idfra`."""
    root = package_root()
    names = []
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names.append(".".join(parts))
    return [name for name in names if name not in SCRIPT_MODULES]


def imports_alone(modules: list[str]) -> dict[str, str | None]:
    """Each module's error when imported first in a process of its own (None: it imports)."""
    with tempfile.TemporaryDirectory() as cwd:
        done = subprocess.run(
            [sys.executable, import_alone.__file__, str(package_root()), *modules],
            capture_output=True,
            text=True,
            timeout=ALL_IMPORTS_TIMEOUT_S,
            env=clean_env(),
            cwd=cwd,
        )
    assert done.returncode == 0, done.stderr
    results: dict[str, str | None] = json.loads(done.stdout.splitlines()[-1])
    return results


def test_the_walk_finds_the_package_layers() -> None:
    modules = package_modules()
    assert {"idfra", "idfra.cli", "idfra.cli.app", "idfra.sim.robot", "idfra.llm.client"} <= set(
        modules
    )
    assert "idfra.__main__" not in modules


def test_every_module_imports_alone_in_a_fresh_interpreter() -> None:
    modules = package_modules()
    results = imports_alone(modules)
    assert sorted(results) == sorted(modules)
    failures = [error for error in results.values() if error is not None]
    assert not failures, "modules that do not import on their own:\n" + "\n".join(failures)


def test_the_libraries_loaded_first_are_the_packages_own_module_level_imports() -> None:
    modules = {name.partition(":")[0] for name in import_alone.third_party_imports(package_root())}
    assert {"numpy", "pydantic", "typer", "scipy.sparse", "pybullet", "openai"} <= modules
    assert not [name for name in modules if name.split(".")[0] in ("idfra", "__future__")]
    assert "ray" not in modules and "matplotlib" not in modules  # inside functions only


def test_a_module_in_an_import_cycle_fails_alone_and_the_others_import(tmp_path: Path) -> None:
    package = tmp_path / "cyclic"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("from cyclic.b import B\n\nA = 1\n")
    (package / "b.py").write_text("from cyclic.a import A\n\nB = 2\n")
    (package / "fine.py").write_text("import json\n\nC = json.dumps(3)\n")
    done = subprocess.run(
        [sys.executable, import_alone.__file__, str(package),
         "cyclic.a", "cyclic.b", "cyclic.fine", "cyclic"],
        capture_output=True, text=True, timeout=ALL_IMPORTS_TIMEOUT_S,
        env={**clean_env(), "PYTHONPATH": str(tmp_path)}, cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    results = json.loads(done.stdout.splitlines()[-1])
    assert sorted(results) == ["cyclic", "cyclic.a", "cyclic.b", "cyclic.fine"]
    assert results["cyclic"] is None and results["cyclic.fine"] is None
    for name, other in (("a", "A"), ("b", "B")):
        error = results[f"cyclic.{name}"]
        assert error.startswith(f"cyclic.{name} (exit 1):"), error
        assert f"ImportError: cannot import name '{other}' from partially initialized" in error
