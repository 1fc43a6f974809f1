"""``DIR/results/``: Table I, Table II, Fig. 5, the survey pairs and summary.json, from an
experiment directory's completed tasks."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from idfra.experiment.record import load_record
from idfra.experiment.results.designs import RESULTS_DIR, Design, collect_designs
from idfra.experiment.results.fig5 import (
    Fig5,
    Judge,
    ManualJudge,
    RulesJudge,
    VlmJudge,
    cumulative_scores,
    fig5,
    read_facts,
    write_fig5,
)
from idfra.experiment.results.pairs import survey_pairs
from idfra.experiment.results.table1 import Table1, aggregate, rank_designs, write_table1
from idfra.experiment.results.table2 import feasibility, write_table2
from idfra.experiment.spec import ExperimentSpec, evaluator_configured
from idfra.storage import make_dirs, write_json_atomic

SUMMARY_FILE = "summary.json"
EVALUATION_FILE = "evaluation.json"  # the evaluator model, its cost, the renders' fill
EVALUATION_LLM_DIR = "evaluation"  # transcript and answer cache of the evaluator


def evaluate_experiment(
    root: Path,
    *,
    workers: int = 1,
    env: Mapping[str, str] | None = None,
    request_slot: Callable[[], Any] | None = None,
    allow_identical: bool = False,
    say: Callable[[str], None] = lambda message: None,
) -> dict[str, Any]:
    """Write every result file; returns the summary.json object. A survey pair whose two
    renders are byte-identical is reported and left out, unless ``allow_identical``.

    Raises:
        InputError: not an experiment directory, a bad manual verdicts file.
        LLMError: the evaluator's server failed.
    """
    env = os.environ if env is None else env
    root = Path(root)
    record = load_record(root)
    spec = record.parsed_spec(str(root))
    results = root / RESULTS_DIR
    make_dirs(results)
    designs = collect_designs(record, root)
    say(f"evaluating {len(designs)} designs of {len(record.tasks)} tasks")
    client = _evaluator(spec, results, env, request_slot)
    table1 = _table1(spec, designs, client, root, say)
    write_table1(table1, results)
    table2 = feasibility(
        designs,
        [e.target for e in spec.feasibility_targets()],
        trials=spec.feasibility.trials,
        seed=spec.seed,
        workers=workers,
        say=say,
    )
    write_table2(table2, results)
    figure = _fig5(spec, record_designs=designs, client=client)
    write_fig5(figure, results)
    survey_pairs(designs, results, seed=spec.seed, allow_identical=allow_identical, say=say)
    cost: dict[str, float] = {m: 0.0 for m in spec.methods}
    for task in record.tasks:
        cost[task.method] = round(cost.get(task.method, 0.0) + task.cost_usd, 6)
    summary = {
        "spec": record.spec,
        "tasks": record.counts(),
        "table1": table1.summary_rows(),
        "table2": table2.rows,
        "fig5": figure.summary(),
        "cost_usd": cost,
    }
    write_json_atomic(results / SUMMARY_FILE, summary)
    write_json_atomic(
        results / EVALUATION_FILE,
        {
            "evaluator_model": table1.evaluator_model,
            "table1_assessed": table1.assessed,
            "table1_reason": table1.reason,
            "designer_model": spec.model if spec.agent == "llm" else None,
            "fig5_judge": spec.iterations.judge,
            "evaluation_cost_usd": round(client.usage.cost_usd, 6) if client else 0.0,
            "renders": [_render_entry(d, root) for d in designs],
        },
    )
    return summary


def _render_entry(design: Design, root: Path) -> dict[str, Any]:
    return {
        "method": design.method,
        "target": design.target,
        "run": design.run,
        "image": str(design.render.relative_to(root)),
        "fill": design.fill,
    }


def _evaluator(
    spec: ExperimentSpec,
    results: Path,
    env: Mapping[str, str],
    request_slot: Callable[[], Any] | None,
) -> Any:
    if not evaluator_configured(spec, env):
        return None
    from idfra.llm import LLMClient

    return LLMClient(
        model=spec.evaluator_model,
        base_url=spec.evaluator_base_url,
        run_dir=results / EVALUATION_LLM_DIR,
        env=env,
        request_slot=request_slot,
    )


def _table1(
    spec: ExperimentSpec,
    designs: list[Design],
    client: Any,
    root: Path,
    say: Callable[[str], None],
) -> Table1:
    if client is None:
        return Table1(
            assessed=False,
            reason="no model server configured for the evaluator (set OPENAI_API_KEY, or "
            "give recognition.base_url or base_url in the spec)",
            evaluator_model=None,
        )
    if not designs:
        return Table1(assessed=False, reason="no task completed", evaluator_model=client.model)
    lines = rank_designs(
        designs,
        client,
        ns=spec.recognition.n,
        trials=spec.recognition.trials,
        seed=spec.seed,
        root=root,
        parallel=spec.max_concurrent_requests,
        say=say,
    )
    overall, per_target = aggregate(
        lines, spec.methods, spec.recognition.n, [e.target for e in spec.target_entries()]
    )
    return Table1(
        assessed=True,
        reason=None,
        evaluator_model=client.model,
        overall=overall,
        per_target=per_target,
        trials=lines,
    )


def _fig5(spec: ExperimentSpec, *, record_designs: list[Design], client: Any) -> Fig5:
    judge: Judge
    manual = spec.iterations.manual_file
    if manual is not None:
        judge = ManualJudge(manual)
    elif spec.iterations.judge == "vlm":
        if client is None:
            from idfra.errors import ConfigError

            raise ConfigError('iterations.judge: "vlm" needs a model server for the evaluator')
        judge = VlmJudge(client, {e.target: e.blocks for e in spec.target_entries()})
    else:
        judge = RulesJudge()
    series = {}
    for design in record_designs:
        if design.method != "idfra":
            continue
        facts = read_facts(design.run_dir)
        series[(design.target, design.run)] = cumulative_scores(
            design.target, design.run, facts, judge
        )
    return fig5(series)
