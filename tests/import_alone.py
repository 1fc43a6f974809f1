"""Import each named module first, in a process of its own (``import_alone.py ROOT MODULE...``).

ROOT is the package's directory. This interpreter imports the libraries that the package's
modules import at module level (never a module of the package), then forks one child per
MODULE; the child imports MODULE, so it is the first of the package's modules to load there.
Prints one JSON object: each MODULE's error (its last lines), or null when it imported.

A library that fails to load here is left to the child, which then fails as a fresh
interpreter would. Each child is bounded by an alarm of ``CHILD_TIMEOUT_S``.
"""

from __future__ import annotations

import ast
import importlib
import json
import os
import signal
import sys
import traceback
from pathlib import Path

CHILD_TIMEOUT_S = 120  # one module's import, libraries already loaded
ERROR_LINES = 3  # of the traceback, in the report of a failed import


def _module_level(tree: ast.Module) -> list[ast.stmt]:
    """The statements run when the module is imported (function bodies are not)."""
    found: list[ast.stmt] = []
    pending: list[ast.stmt] = list(tree.body)
    while pending:
        node = pending.pop(0)
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        found.append(node)
        for field in ("body", "orelse", "finalbody", "handlers"):
            pending.extend(getattr(node, field, []))
    return found


def third_party_imports(root: Path) -> list[str]:
    """What the package's modules import at module level from outside the package, as
    ``module`` or ``module:name`` (``from module import name``), in the order first met."""
    own = root.name
    names: dict[str, None] = {}
    for path in sorted(root.rglob("*.py")):
        for node in _module_level(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                modules = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                modules = [f"{node.module}:{alias.name}" for alias in node.names]
            else:
                continue
            for name in modules:
                if name.split(":")[0].split(".")[0] not in (own, "__future__"):
                    names.setdefault(name)
    return list(names)


def preload(names: list[str]) -> None:
    """Import each library as the package's modules do; one that fails is skipped."""
    for name in names:
        module_name, _, attribute = name.partition(":")
        try:
            module = importlib.import_module(module_name)
            if attribute and attribute != "*" and not hasattr(module, attribute):
                importlib.import_module(f"{module_name}.{attribute}")  # a submodule
        except Exception:
            continue


def import_in_child(module: str) -> str | None:
    """Fork; the child imports ``module``. Its error's last lines, or None."""
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: report through the pipe, never return into the parent's code
        os.close(read_end)
        quiet = os.open(os.devnull, os.O_WRONLY)
        os.dup2(quiet, 1)  # what a module prints must not mix with the report
        signal.alarm(CHILD_TIMEOUT_S)
        code = 0
        try:
            importlib.import_module(module)
        except BaseException:
            code = 1
            os.write(write_end, traceback.format_exc().encode())
        os._exit(code)
    os.close(write_end)
    with os.fdopen(read_end, "rb") as pipe:
        told = pipe.read().decode(errors="replace")
    _, status = os.waitpid(pid, 0)
    if os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0:
        return None
    if os.WIFSIGNALED(status):
        signum = os.WTERMSIG(status)
        return f"{module} (killed by signal {signum}: over {CHILD_TIMEOUT_S} s or a crash)"
    tail = "\n    ".join(told.strip().splitlines()[-ERROR_LINES:])
    return f"{module} (exit {os.WEXITSTATUS(status)}):\n    {tail}"


def main(argv: list[str]) -> int:
    root, modules = Path(argv[0]), argv[1:]
    preload(third_party_imports(root))
    results = {module: import_in_child(module) for module in modules}
    print(json.dumps(results))
    return 0


if __name__ == "__main__":
    del sys.path[0]  # this folder: the children find modules as a fresh interpreter does
    sys.exit(main(sys.argv[1:]))
