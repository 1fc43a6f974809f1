"""The commented spec template that ``idfra experiment init`` prints."""

from __future__ import annotations

from idfra.experiment.spec import (
    DEFAULT_MAX_CONCURRENT_REQUESTS,
    PAPER_CANDIDATES,
    PAPER_FEASIBILITY_TARGETS,
    PAPER_FEASIBILITY_TRIALS,
    PAPER_N,
    PAPER_RECOGNITION_TRIALS,
    PAPER_RUNS,
)

TEMPLATE = """\
# idfra experiment spec: targets x methods x runs, then Table I, Table II, Fig. 5, survey pairs.
# Run it with:  idfra experiment run {file} --out DIR [--workers K] [--address auto|ray://HOST:10001]
name = "{name}"
# "paper" = the 15 paper targets with their block sets, or a list of names and tables:
#   ["giraffe", {{target = "Taj Mahal", blocks = "tajmahal"}}]
targets = {targets}
methods = ["idfra", "bloxnet"]
runs = {runs}                       # independent runs per (method, target); seeds derived from seed
seed = 0
agent = "{agent}"                 # "llm" or "offline" (rule-based agents, no model)
model = "gpt-4o"                 # the designer; base_url = "http://..." for another server
                                 # the key is read only from OPENAI_API_KEY
max_concurrent_requests = {concurrency}      # model requests in flight across all workers
# max_cost_usd = 50.0            # no new task starts once spend + in-flight estimate reach it

[idfra]
iterations = {iterations}                # iteration 0 is the initial design

[bloxnet]
candidates = {candidates}                # Blox-Net's designs per target (its Fig. 3b: 10)
corrections = 2                # correction rounds per candidate

[recognition]                  # Table I
n = {n}             # list lengths: the target and N - 1 distractors
trials = {trials}
model = "gpt-4o"               # the evaluator; may differ from the designer's model

[feasibility]                  # Table II: robot builds of each selected design
targets = {feasibility_targets}
trials = {feasibility_trials}

[iterations]                   # Fig. 5
judge = "rules"                # "rules" | "vlm" | "manual:verdicts.csv" (target,run,i,j,winner)
"""


def _toml_list(values: object) -> str:
    import json

    return json.dumps(values, ensure_ascii=False).replace('", "', '", "')


def spec_template(*, paper: bool = False) -> str:
    """A valid, commented spec: the paper's settings, or a small offline try-out."""
    if paper:
        values = {
            "name": "paper",
            "targets": '"paper"',
            "runs": PAPER_RUNS,
            "agent": "llm",
            "concurrency": DEFAULT_MAX_CONCURRENT_REQUESTS,
            "iterations": 10,
            "candidates": PAPER_CANDIDATES,
            "n": _toml_list(list(PAPER_N)),
            "trials": PAPER_RECOGNITION_TRIALS,
            "feasibility_targets": _toml_list(list(PAPER_FEASIBILITY_TARGETS)),
            "feasibility_trials": PAPER_FEASIBILITY_TRIALS,
        }
    else:
        values = {
            "name": "try-out",
            "targets": '["giraffe", {target = "Taj Mahal", blocks = "tajmahal"}]',
            "runs": 1,
            "agent": "offline",
            "concurrency": DEFAULT_MAX_CONCURRENT_REQUESTS,
            "iterations": 3,
            "candidates": 3,
            "n": _toml_list([5, 10]),
            "trials": 1,
            "feasibility_targets": _toml_list(["giraffe"]),
            "feasibility_trials": 2,
        }
    return TEMPLATE.format(file=f"{values['name']}.toml", **values)
