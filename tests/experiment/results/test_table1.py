"""Table I with the local scripted server (ranking answers known in advance)."""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from idfra.evaluation.distractors import all_names
from idfra.experiment import evaluate_experiment
from tests.experiment.helpers import FIRST, LAST, experiment_dir, two_target_spec
from tests.fake_openai_server import FakeOpenAIServer, alphabetical_ranker, is_reask, shown_names


def test_table1_counts_an_answer_that_stays_invalid_as_rank_n(tmp_path: Path):
    names = [n.casefold() for n in all_names()]
    assert FIRST.casefold() < min(names) and LAST.casefold() > max(names)
    with FakeOpenAIServer() as server:
        # the first list of 5 names holding FIRST (idfra, run 0, N = 5, trial 0) stays invalid
        server.default = alphabetical_ranker(
            invalid=lambda shown: len(shown) == 5 and FIRST in shown
        )
        root = experiment_dir(tmp_path / "exp", two_target_spec(server.url), [(0, True, True)] * 2)
        slots: list[int] = []

        @contextmanager
        def request_slot() -> Iterator[None]:
            slots.append(1)
            yield

        summary = evaluate_experiment(root, env={}, request_slot=request_slot)
        asked = [r for r in server.requests if not is_reask(r)]
        assert len(slots) == len(server.requests)  # the experiment's limit holds every request
    assert summary["table1"] == [
        {"method": "idfra", "n": 5, "top1": 37.5, "mean_rank": 3.5, "relative_rank": 70.0,
         "trials": 8, "failed": 1},
        {"method": "bloxnet", "n": 5, "top1": 50.0, "mean_rank": 3.0, "relative_rank": 60.0,
         "trials": 8, "failed": 0},
        {"method": "idfra", "n": 10, "top1": 50.0, "mean_rank": 5.5, "relative_rank": 55.0,
         "trials": 8, "failed": 0},
        {"method": "bloxnet", "n": 10, "top1": 50.0, "mean_rank": 5.5, "relative_rank": 55.0,
         "trials": 8, "failed": 0},
    ]  # fmt: skip
    results = root / "results"
    lines = [json.loads(x) for x in (results / "recognition_trials.jsonl").read_text().splitlines()]
    assert len(lines) == 2 * 2 * 2 * 2 * 2 == len(asked)
    assert [line["candidates"] for line in lines] == [shown_names(r) for r in asked]
    failed = [line for line in lines if line["error"]]
    assert len(failed) == 1
    # a valid answer is kept as the model ranked the names, beside the render it was shown
    answered = [line for line in lines if not line["error"]]
    assert all(line["ranking"] == sorted(line["candidates"], key=str.casefold) for line in answered)
    assert [line["image"] for line in lines[:2]] == ["results/renders/idfra/aardvark-den/0.png"] * 2
    assert failed[0] | {"error": None, "candidates": None, "image": None} == {
        "method": "idfra", "target": FIRST, "run": 0, "n": 5, "trial": 0, "image": None,
        "candidates": None, "ranking": None, "target_rank": 5, "error": None,
    }  # fmt: skip
    # both methods' designs of a target in a run are ranked against the same lists
    key = ("target", "run", "n", "trial")
    lists = {}
    for line in lines:
        lists.setdefault(tuple(line[k] for k in key), []).append(line["candidates"])
    assert all(len(v) == 2 and v[0] == v[1] for v in lists.values())
    assert "| 5 | idfra | 37.50% | 3.50 | 70.00% | 8 | 1 |" in (results / "table1.md").read_text()
    assert "Evaluator model: judge-model" in (results / "table1.md").read_text()
    csv_rows = (results / "table1.csv").read_text().splitlines()
    assert csv_rows[0] == "method,n,target,top1,mean_rank,relative_rank,trials,failed"
    # run 0: ranks 5 (failed) and 1; run 1: 1 and 1
    assert f"idfra,5,{FIRST},75.0,2.0,40.0,4,1" in csv_rows
    evaluation = json.loads((results / "evaluation.json").read_text())
    assert evaluation["evaluator_model"] == "judge-model"
    assert len(evaluation["renders"]) == 8
    assert all(r["fill"] >= 0.6 for r in evaluation["renders"])


def test_parallel_rankings_give_the_same_lines_in_the_same_order(tmp_path: Path):
    from idfra.experiment.results.designs import Design
    from idfra.experiment.results.table1 import rank_designs
    from idfra.llm import LLMClient
    from tests.evaluation.helpers import write_png
    from tests.fake_openai_server import Text

    designs = [
        Design(method, target, "giraffe", 0, tmp_path, tmp_path / "p.json",
               write_png(tmp_path / f"{method}-{target}.png"), 0.8)
        for method in ("idfra", "bloxnet") for target in ("giraffe", "house")
    ]  # fmt: skip
    ranker = alphabetical_ranker()
    results = []
    for parallel in (1, 2, 3):  # each answer waits long enough for 3 requests to overlap
        with FakeOpenAIServer(default=lambda r: Text(ranker(r), delay_s=0.25)) as server:
            client = LLMClient(base_url=server.url, model="m")
            lines = rank_designs(
                designs, client, ns=[5, 10], trials=2, seed=3, root=tmp_path, parallel=parallel
            )
            results.append((lines, server.max_in_flight))
    (one, one_flight), (two, two_flight), (three, three_flight) = results
    assert len(one) == 4 * 2 * 2 and one == two == three
    assert (one_flight, two_flight, three_flight) == (1, 2, 3)
