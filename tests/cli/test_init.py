"""`cli/__init__.py`: registering every command loads no heavy library (fast `idfra --help`)."""

import json
import subprocess
import sys

from tests.cli_runner import clean_env

HEAVY = ("pybullet", "openai", "matplotlib", "numpy", "scipy", "PIL", "shapely", "pydantic")
PROBE = f"""
import json, sys
from idfra.cli import COMMAND_MODULES, register_commands
register_commands()
from idfra.cli.app import app
print(json.dumps({{
    "loaded": [m for m in {HEAVY!r} if m in sys.modules],
    "modules": [m for m in COMMAND_MODULES if f"idfra.cli.{{m}}" in sys.modules],
    "commands": [c.name for c in app.registered_commands],
    "groups": [g.name for g in app.registered_groups],
}}))
"""


def test_registering_every_command_imports_no_heavy_library():
    done = subprocess.run(
        [sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=60, env=clean_env()
    )
    assert done.returncode == 0, done.stderr
    probe = json.loads(done.stdout)
    assert probe["loaded"] == []
    assert {"run", "bloxnet", "execute", "trials", "check", "render"} <= set(probe["commands"])
    assert {"schema", "evaluate"} <= set(probe["groups"])
    assert len(probe["modules"]) == len(set(probe["modules"])) >= 8
