"""An LLM experiment against the local scripted server: the tasks' model calls go through the
request slots, their cost is recorded, and Table I is assessed by a separate evaluator."""

from __future__ import annotations

import json
from pathlib import Path

from idfra.experiment import evaluate_experiment, parse_spec, run_experiment
from tests.cli.test_baseline import design_dialogue, positions
from tests.fake_openai_server import (
    FakeOpenAIServer,
    alphabetical_ranker,
    by_temperature,
    last_user_text,
    shown_names,
)

SECRET = "sk-experiment-secret-0123456789"
GUESSES = json.dumps({"description": "legs under a slab", "guesses": ["giraffe", "table"]})
RATING = json.dumps({"reason": "a long neck", "rating": 4})


def test_llm_blox_net_tasks_record_cost_and_table1_uses_the_evaluator(tmp_path: Path, monkeypatch):
    ranker = alphabetical_ranker()

    def at_zero(request: dict) -> str:
        if shown_names(request):
            return ranker(request)
        return RATING if "1 to 5" in last_user_text(request) else GUESSES

    with FakeOpenAIServer() as server:
        server.default = by_temperature({0.5: design_dialogue(positions(32.5)) * 2, 0.0: at_zero})
        monkeypatch.setenv("OPENAI_API_KEY", SECRET)
        spec = parse_spec(
            {
                "targets": ["giraffe"],
                "methods": ["bloxnet"],
                "runs": 2,
                "agent": "llm",
                "base_url": server.url,
                "model": "gpt-4o",
                "max_concurrent_requests": 1,
                "bloxnet": {"candidates": 1, "corrections": 0},
                "recognition": {"n": [5], "trials": 1, "model": "gpt-4o-mini"},
                "feasibility": {"targets": []},
            }
        )
        record = run_experiment(spec, tmp_path)
        summary = evaluate_experiment(tmp_path)
        models = [r["model"] for r in server.requests]
    assert [t.status for t in record.tasks] == ["completed", "completed"], record.tasks
    # 4 design calls + guesses + rating per run at gpt-4o prices, from the transcripts
    assert all(t.cost_usd > 0 for t in record.tasks)
    assert summary["cost_usd"]["bloxnet"] == round(sum(t.cost_usd for t in record.tasks), 6)
    for task in record.tasks:  # each run's summary names its model and what its calls used
        written = json.loads((tmp_path / task.run_dir / "bloxnet.json").read_text())
        assert written["model"] == "gpt-4o"
        assert written["usage"]["calls"] == 6
        assert round(written["usage"]["cost_usd"], 6) == task.cost_usd
    assert models.count("gpt-4o") == 2 * 6 and models.count("gpt-4o-mini") == 2
    assert server.max_in_flight == 1
    [row] = summary["table1"]
    assert row["method"] == "bloxnet" and row["trials"] == 2 and row["failed"] == 0
    lines = [json.loads(x) for x in (tmp_path / "results" / "recognition_trials.jsonl").open()]
    ranks = [1 + sum(c.casefold() < "giraffe" for c in line["candidates"]) for line in lines]
    assert [line["target_rank"] for line in lines] == ranks  # the alphabetical answers
    assert row["mean_rank"] == sum(ranks) / 2 and row["top1"] == 50.0 * ranks.count(1)
    evaluation = json.loads((tmp_path / "results" / "evaluation.json").read_text())
    assert evaluation["evaluator_model"] == "gpt-4o-mini"
    assert evaluation["designer_model"] == "gpt-4o"
    for path in tmp_path.rglob("*"):
        if path.is_file() and path.suffix in {".json", ".jsonl", ".md", ".csv"}:
            assert SECRET not in path.read_text(encoding="utf-8", errors="ignore"), path
