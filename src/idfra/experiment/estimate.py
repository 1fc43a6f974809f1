"""What an experiment will ask of the model, before it starts: calls, tokens, cost.

Call counts follow the paper's pipeline per iteration and per candidate (DESIGN §1, the
Blox-Net reference §1.3); tokens per call are typical sizes of our prompts (text plus images
at the API's image price), so the figure is an estimate, printed as one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from idfra.experiment.spec import ExperimentSpec

# calls of one IDfRA run
IDFRA_DESIGN_CALLS = 4  # description, plan, order, positions (iteration 0)
IDFRA_REPLAN_CALLS = 3  # replan, order, position (each later iteration)
IDFRA_JUDGE_CALLS = 1  # per iteration
SELECTOR_ORDERS = 2  # each knockout match is asked in both orders
# calls of one Blox-Net candidate
BLOXNET_DESIGN_CALLS = 4
BLOXNET_RATING_CALLS = 2  # guesses, then the 1-5 rating
VLM_JUDGE_ORDERS = 2  # Fig. 5's vlm judge asks each pair in both orders

# typical (input, output) tokens of one call of each kind
TOKENS_TEXT_CALL = (1_800, 700)  # a design or replan stage
TOKENS_JUDGE_CALL = (9_000, 600)  # keyframes and final views
TOKENS_PAIR_CALL = (2_000, 150)  # two renders side by side
TOKENS_CORRECTION_CALL = (2_500, 900)  # two side views and the plan
TOKENS_RATING_CALL = (1_200, 300)  # one render
TOKENS_RANKING_CALL = (1_100, 120)  # one render, N names


@dataclass
class Line:
    """One kind of call: how many, at what size."""

    what: str
    model: str
    calls: int
    input_tokens: int
    output_tokens: int
    cost_usd: float = 0.0


@dataclass
class Estimate:
    tasks: int
    lines: list[Line] = field(default_factory=list)
    unknown_prices: list[str] = field(default_factory=list)

    @property
    def calls(self) -> int:
        return sum(line.calls for line in self.lines)

    @property
    def input_tokens(self) -> int:
        return sum(line.input_tokens for line in self.lines)

    @property
    def output_tokens(self) -> int:
        return sum(line.output_tokens for line in self.lines)

    @property
    def cost_usd(self) -> float:
        return round(sum(line.cost_usd for line in self.lines), 2)

    def to_json(self) -> dict[str, object]:
        return {
            "tasks": self.tasks,
            "calls": self.calls,
            "input_tokens": self.input_tokens,
            "output_tokens": self.output_tokens,
            "cost_usd": self.cost_usd,
            "lines": [line.__dict__ for line in self.lines],
            "unknown_prices": self.unknown_prices,
        }


def _line(what: str, model: str, calls: int, tokens: tuple[int, int]) -> Line:
    return Line(what, model, calls, calls * tokens[0], calls * tokens[1])


def serial_answers(spec: ExperimentSpec, method: str) -> int:
    """The most model answers one task of ``method`` waits for one after another (answers a
    task asks for side by side count once): the length of its chain at the model server.

    IDfRA: the design, then per later iteration the Judge and the Replanner's stages, the last
    Judge, and one answer per knockout round (every iteration a candidate). Blox-Net: one
    candidate's design, corrections (at their most) and rating (the candidates side by side).
    """
    if method == "idfra":
        n_iter = spec.idfra.iterations
        rounds = math.ceil(math.log2(n_iter))  # 0 for a single iteration
        later = (n_iter - 1) * (IDFRA_JUDGE_CALLS + IDFRA_REPLAN_CALLS)
        return IDFRA_DESIGN_CALLS + later + IDFRA_JUDGE_CALLS + rounds
    return BLOXNET_DESIGN_CALLS + spec.bloxnet.corrections + BLOXNET_RATING_CALLS


def estimate(spec: ExperimentSpec, *, evaluator: bool) -> Estimate:
    """The calls of every task and of the evaluation (``evaluator``: Table I can be assessed).

    Blox-Net's corrections are counted at their most (every candidate corrected every round).
    """
    from idfra.llm import PriceTable

    targets = len(spec.target_entries())
    runs = spec.runs
    result = Estimate(tasks=len(spec.methods) * targets * runs)
    if spec.agent == "llm":
        n_iter = spec.idfra.iterations
        if "idfra" in spec.methods:
            count = targets * runs
            stages = IDFRA_DESIGN_CALLS + IDFRA_REPLAN_CALLS * (n_iter - 1)
            result.lines += [
                _line("idfra design and replan", spec.model, count * stages, TOKENS_TEXT_CALL),
                _line("idfra judge", spec.model, count * n_iter * IDFRA_JUDGE_CALLS,
                      TOKENS_JUDGE_CALL),
                _line("idfra selector", spec.model,
                      count * (n_iter - 1) * SELECTOR_ORDERS, TOKENS_PAIR_CALL),
            ]  # fmt: skip
        if "bloxnet" in spec.methods:
            designs = targets * runs * spec.bloxnet.candidates
            result.lines += [
                _line("bloxnet design", spec.model, designs * BLOXNET_DESIGN_CALLS,
                      TOKENS_TEXT_CALL),
                _line("bloxnet correction (at most)", spec.model,
                      designs * spec.bloxnet.corrections, TOKENS_CORRECTION_CALL),
                _line("bloxnet rating", spec.model, designs * BLOXNET_RATING_CALLS,
                      TOKENS_RATING_CALL),
            ]  # fmt: skip
    if evaluator:
        rankings = len(spec.methods) * targets * runs * len(spec.recognition.n)
        result.lines.append(
            _line("table I ranking", spec.evaluator_model,
                  rankings * spec.recognition.trials, TOKENS_RANKING_CALL)
        )  # fmt: skip
        if spec.iterations.judge == "vlm" and "idfra" in spec.methods:
            n_iter = spec.idfra.iterations
            pairs = targets * runs * n_iter * (n_iter - 1) // 2
            result.lines.append(
                _line("fig. 5 vlm judge", spec.evaluator_model, pairs * VLM_JUDGE_ORDERS,
                      TOKENS_PAIR_CALL)
            )  # fmt: skip
    prices = PriceTable()
    for line in result.lines:
        price = prices.price_for(line.model)
        if price is None:
            if line.model not in result.unknown_prices:
                result.unknown_prices.append(line.model)
            continue
        line.cost_usd = round(
            (line.input_tokens * price.input + line.output_tokens * price.output) / 1e6, 4
        )
    return result


def describe(estimate_: Estimate) -> list[str]:
    """The estimate as lines for a person."""
    lines = [
        f"{line.what}: {line.calls} calls, {line.input_tokens:,} in / {line.output_tokens:,} "
        f"out tokens, ~${line.cost_usd:.2f} ({line.model})"
        for line in estimate_.lines
        if line.calls
    ]
    lines.append(
        f"estimate: {estimate_.tasks} tasks, {estimate_.calls} model calls, "
        f"{estimate_.input_tokens:,} input + {estimate_.output_tokens:,} output tokens, "
        f"~${estimate_.cost_usd:.2f}"
    )
    if estimate_.unknown_prices:
        lines.append(f"no price known for {', '.join(estimate_.unknown_prices)} (counted as $0)")
    return lines
