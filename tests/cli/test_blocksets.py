"""`idfra blocksets --json`: the bundled block sets as one object."""

import json

from tests.cli_runner import idfra


def test_blocksets_json_lists_the_bundled_sets():
    sets = json.loads(idfra("blocksets", "--json").stdout)
    assert sets["giraffe"]["small-25x25x25-cuboid"]["number_available"] == 6
