"""The evaluation's decisions before any model is asked: which evaluator it makes, why Table I
is not assessed, and which Fig. 5 judge needs a model server."""

from __future__ import annotations

from pathlib import Path

import pytest

from idfra.errors import ConfigError
from idfra.experiment.results.evaluate import _evaluator, _fig5, _table1
from idfra.experiment.spec import parse_spec
from idfra.llm import LLMClient
from tests.experiment.helpers import two_target_spec

NOT_CONFIGURED = (
    "no model server configured for the evaluator (set OPENAI_API_KEY, or give "
    "recognition.base_url or base_url in the spec)"
)


def _spec(judge: str = "rules", base_url: str | None = None):
    value = two_target_spec(base_url, 1)
    value["iterations"] = {"judge": judge}
    return parse_spec(value)


def test_without_a_key_or_a_server_there_is_no_evaluator(tmp_path: Path):
    assert _evaluator(_spec(), tmp_path, {}, None) is None
    assert _evaluator(_spec(), tmp_path, {"OPENAI_API_KEY": "  "}, None) is None


def test_the_evaluator_asks_the_recognition_model_and_keeps_its_transcript_in_results(
    tmp_path: Path,
):
    def slot():
        return open(tmp_path / "slot", "w")  # any context manager

    client = _evaluator(_spec(), tmp_path / "results", {"OPENAI_API_KEY": "sk-test"}, slot)
    assert isinstance(client, LLMClient)
    assert client.model == "judge-model"
    assert client.transcript is not None
    assert client.transcript.run_dir == tmp_path / "results" / "evaluation"
    assert client.cache is not None
    assert client.server._request_slot is slot
    served = _evaluator(_spec(base_url="http://127.0.0.1:9/v1"), tmp_path, {}, None)
    assert isinstance(served, LLMClient) and served.base_url == "http://127.0.0.1:9/v1"


def test_table1_says_why_it_is_not_assessed(tmp_path: Path):
    said: list[str] = []
    table = _table1(_spec(), [], None, tmp_path, said.append)
    assert (table.assessed, table.reason, table.evaluator_model) == (False, NOT_CONFIGURED, None)
    assert (table.overall, table.per_target, table.trials) == ([], [], [])
    client = LLMClient(model="judge-model", env={"OPENAI_API_KEY": "sk-test"})
    table = _table1(_spec(), [], client, tmp_path, said.append)
    assert (table.assessed, table.reason, table.evaluator_model) == (
        False,
        "no task completed",
        "judge-model",
    )
    assert said == []


def test_the_vlm_judge_needs_a_model_server_and_the_rules_judge_none():
    with pytest.raises(ConfigError) as caught:
        _fig5(_spec("vlm"), record_designs=[], client=None)
    assert str(caught.value) == 'iterations.judge: "vlm" needs a model server for the evaluator'
    client = LLMClient(model="judge-model", env={"OPENAI_API_KEY": "sk-test"})
    assert _fig5(_spec("vlm"), record_designs=[], client=client).summary() == {
        "iterations": [],
        "mean": [],
        "std": [],
    }
    assert _fig5(_spec(), record_designs=[], client=None).series == {}
