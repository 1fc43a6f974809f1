"""The templates ``idfra experiment init`` prints are valid specs."""

from __future__ import annotations

import tomllib

from idfra.experiment import parse_spec, spec_template
from idfra.experiment.spec import PAPER_TARGETS


def test_both_templates_are_valid_specs_and_the_paper_one_has_the_paper_settings():
    small = parse_spec(tomllib.loads(spec_template()))
    paper = parse_spec(tomllib.loads(spec_template(paper=True)))
    assert small.agent == "offline" and len(small.target_entries()) == 2
    assert [(e.target, e.blocks) for e in paper.target_entries()] == list(PAPER_TARGETS)
    assert paper.runs == 3 and paper.idfra.iterations == 10 and paper.bloxnet.candidates == 10
    assert paper.recognition.n == [5, 10, 15, 20]
    assert [e.target for e in paper.feasibility_targets()] == [
        "Giraffe", "House", "Jungle", "Robot", "Shark", "Taj Mahal",
    ]  # fmt: skip
