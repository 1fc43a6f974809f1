"""`idfra schema plan`: the plan file's JSON Schema as one object."""

import json

from tests.cli_runner import idfra


def test_schema_plan_prints_the_plan_schema():
    schema = json.loads(idfra("schema", "plan").stdout)
    assert "blocks" in schema["properties"]
