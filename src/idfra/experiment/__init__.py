"""Experiments: the paper's whole evaluation (§IV) from one spec, IDfRA against Blox-Net.

Public API:
    load_spec(path) -> ExperimentSpec           a TOML spec; errors name the key
    spec_template(paper=False) -> str           the commented template of ``experiment init``
    plan_tasks(spec) -> list[Task]              one task per (method, target, run)
    estimate(spec, evaluator=) -> Estimate      model calls, tokens and cost before a run
    run_experiment(spec, root, workers=, address=) -> ExperimentRecord   (experiment.json)
    evaluate_experiment(root) -> dict           results/ and the summary.json object
    FileSlots, ActorSlots                       model requests in flight across workers
"""

from idfra.experiment.estimate import Estimate, describe, estimate
from idfra.experiment.limiter import ActorSlots, FileSlots
from idfra.experiment.record import ExperimentRecord, TaskRecord, load_record
from idfra.experiment.results.evaluate import evaluate_experiment
from idfra.experiment.runner import RichProgress, run_experiment
from idfra.experiment.spec import (
    ExperimentSpec,
    check_model_access,
    evaluator_configured,
    load_spec,
    parse_spec,
)
from idfra.experiment.tasks import Task, plan_tasks
from idfra.experiment.template import spec_template

__all__ = [
    "ActorSlots",
    "Estimate",
    "ExperimentRecord",
    "ExperimentSpec",
    "FileSlots",
    "RichProgress",
    "Task",
    "TaskRecord",
    "check_model_access",
    "describe",
    "estimate",
    "evaluate_experiment",
    "evaluator_configured",
    "load_record",
    "load_spec",
    "parse_spec",
    "plan_tasks",
    "run_experiment",
    "spec_template",
]
