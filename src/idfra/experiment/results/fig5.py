"""Fig. 5 (paper §IV-D): does a design stay the same or improve over its iterations?

Each iteration is compared with every earlier one: 1 if the later is better or equal, else 0.
A design with missing blocks loses to one without; then a stable design (the check says stable
and the robot built it) beats an unstable one; then the more recognisable wins, by the judge:
``rules`` calls them equal, ``vlm`` asks the Selector's pairwise question in both orders (a
split is equal), ``manual:FILE`` reads a person's verdicts (CSV ``target,run,i,j,winner``,
winner = i, j or "equal"). An iteration's cumulative score is its sum over the earlier ones.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Protocol

import numpy as np

from idfra.errors import InputError
from idfra.experiment.spec import target_key
from idfra.jsonfile import decode_text
from idfra.storage import write_bytes_atomic

CSV_FILE = "fig5.csv"
PNG_FILE = "fig5.png"
CSV_FIELDS = ("target", "run", "iteration", "score")
Verdict = Literal["later", "earlier", "equal"]
EQUAL_WORDS = frozenset({"equal", "tie", "=", "same"})


@dataclass(frozen=True)
class IterationFacts:
    """What the ordering reads of one iteration."""

    index: int
    missing_blocks: int
    stable: bool  # the check says stable and the robot built it
    render: Path | None = None


class Judge(Protocol):
    def verdict(
        self, target: str, run: int, later: IterationFacts, earlier: IterationFacts
    ) -> Verdict: ...


class RulesJudge:
    """No resemblance judgement: two designs equal in blocks and stability are equal."""

    def verdict(
        self, target: str, run: int, later: IterationFacts, earlier: IterationFacts
    ) -> Verdict:
        return "equal"


class ManualJudge:
    """A person's verdicts from a CSV ``target,run,i,j,winner``."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.verdicts: dict[tuple[str, int, int, int], str] = {}
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise InputError(f"iterations.judge: cannot read {path} ({exc.strerror})") from None
        text = decode_text(data, source=str(path))
        reader = csv.DictReader(io.StringIO(text))
        needed = {"target", "run", "i", "j", "winner"}
        if not reader.fieldnames or not needed <= set(reader.fieldnames):
            raise InputError(f"{path}: needs the columns target,run,i,j,winner")
        for line_no, row in enumerate(reader, start=2):
            try:
                run, i, j = int(row["run"]), int(row["i"]), int(row["j"])
            except (TypeError, ValueError):
                raise InputError(f"{path}:{line_no}: run, i and j must be integers") from None
            winner = (row["winner"] or "").strip().casefold()
            if winner not in EQUAL_WORDS and winner not in (str(i), str(j)):
                raise InputError(
                    f"{path}:{line_no}: winner must be {i}, {j} or equal, got {row['winner']!r}"
                )
            a, b = sorted((i, j))
            self.verdicts[(target_key(row["target"]), run, a, b)] = winner

    def verdict(
        self, target: str, run: int, later: IterationFacts, earlier: IterationFacts
    ) -> Verdict:
        a, b = sorted((later.index, earlier.index))
        winner = self.verdicts.get((target_key(target), run, a, b))
        if winner is None:
            raise InputError(
                f"{self.path}: no verdict for {target!r} run {run}, iterations {a} and {b}"
            )
        if winner in EQUAL_WORDS:
            return "equal"
        return "later" if int(winner) == later.index else "earlier"


class VlmJudge:
    """The Selector's pairwise call on the two iterations' renders, in both orders."""

    def __init__(self, client: object, blocks_of: dict[str, str]) -> None:
        from idfra.agents.llm import LLMSelector

        self.client = client
        self.selector = LLMSelector(client)  # type: ignore[arg-type]
        self.blocks_of = blocks_of

    def verdict(
        self, target: str, run: int, later: IterationFacts, earlier: IterationFacts
    ) -> Verdict:
        from idfra.agents.base import Context
        from idfra.agents.llm.schemas import WinnerAnswer
        from idfra.blocks import load_blockset
        from idfra.errors import LLMAnswerError

        if later.render is None or earlier.render is None:
            return "equal"
        ctx = Context(target=target, blockset=load_blockset(self.blocks_of[target]))
        picks: list[int | None] = []
        for first, second in ((later, earlier), (earlier, later)):
            messages = self.selector.messages(ctx, first.render, second.render)  # type: ignore[arg-type]
            try:
                answer, _ = self.client.ask_json(  # type: ignore[attr-defined]
                    messages,
                    WinnerAnswer,
                    stage="evaluate.fig5",
                    temperature=0.0,
                    sample_key=f"fig5-{run}-{first.index}-{second.index}",
                )
            except LLMAnswerError:
                picks.append(None)
                continue
            picks.append(first.index if answer.winner == "A" else second.index)
        if picks[0] is not None and picks[0] == picks[1]:
            return "later" if picks[0] == later.index else "earlier"
        return "equal"


def better_or_equal(
    later: IterationFacts, earlier: IterationFacts, verdict: Verdict | None = None
) -> int | None:
    """1 or 0 where blocks or stability decide; None where the judge must."""
    if bool(later.missing_blocks) != bool(earlier.missing_blocks):
        return 0 if later.missing_blocks else 1
    if later.stable != earlier.stable:
        return 1 if later.stable else 0
    if verdict is None:
        return None
    return 0 if verdict == "earlier" else 1


def cumulative_scores(
    target: str, run: int, iterations: Sequence[IterationFacts], judge: Judge
) -> list[int]:
    """The score of iterations 1 .. n-1: how many earlier ones each matched or beat."""
    scores = []
    for i, later in enumerate(iterations):
        if i == 0:
            continue
        score = 0
        for earlier in iterations[:i]:
            decided = better_or_equal(later, earlier)
            if decided is None:
                decided = better_or_equal(
                    later, earlier, judge.verdict(target, run, later, earlier)
                )
            score += int(decided or 0)
        scores.append(score)
    return scores


def read_facts(run_dir: Path) -> list[IterationFacts]:
    """The iterations of an IDfRA run directory."""
    from idfra.evaluation.iterations import iteration_rows

    report = iteration_rows(run_dir)
    return [
        IterationFacts(
            index=row.index,
            missing_blocks=row.missing_blocks,
            stable=row.stable is True and row.success is True,
            render=Path(row.render) if row.render else None,
        )
        for row in report.iterations
    ]


@dataclass(frozen=True)
class Fig5:
    series: dict[tuple[str, int], list[int]]  # (target, run) -> scores of iterations 1..
    iterations: list[int]
    per_target: dict[str, list[float]]  # runs averaged
    mean: list[float]
    std: list[float]

    def summary(self) -> dict[str, list[float] | list[int]]:
        return {"iterations": self.iterations, "mean": self.mean, "std": self.std}


def fig5(series: dict[tuple[str, int], list[int]]) -> Fig5:
    """Mean ± std across targets (each target's runs averaged first)."""
    length = min((len(s) for s in series.values()), default=0)
    targets = list(dict.fromkeys(t for t, _ in series))
    per_target = {}
    for target in targets:
        runs = [s[:length] for (t, _), s in series.items() if t == target]
        per_target[target] = [round(float(v), 4) for v in np.mean(runs, axis=0)] if length else []
    matrix = np.asarray([per_target[t] for t in targets]) if length else np.zeros((0, 0))
    return Fig5(
        series=series,
        iterations=list(range(1, length + 1)),
        per_target=per_target,
        mean=[round(float(v), 4) for v in matrix.mean(axis=0)] if length else [],
        std=[round(float(v), 4) for v in matrix.std(axis=0)] if length else [],
    )


def write_fig5(figure: Fig5, results: Path) -> None:
    """fig5.csv (one row per target, run and iteration) and fig5.png."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_FIELDS)
    for (target, run), scores in figure.series.items():
        for index, score in enumerate(scores, start=1):
            writer.writerow([target, run, index, score])
    write_bytes_atomic(results / CSV_FILE, buffer.getvalue().encode("utf-8"))
    write_bytes_atomic(results / PNG_FILE, plot(figure))


def plot(figure: Fig5) -> bytes:
    """A line per target, the mean dashed, the std shaded (matplotlib, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.0), dpi=120)
    ax = fig.add_subplot()
    x = figure.iterations
    for target, scores in figure.per_target.items():
        ax.plot(x, scores, marker="o", markersize=3, linewidth=1, label=target)
    if x:
        mean, std = np.asarray(figure.mean), np.asarray(figure.std)
        ax.plot(x, mean, "k--", linewidth=2, label="mean")
        ax.fill_between(x, mean - std, mean + std, color="grey", alpha=0.3, label="± std")
    ax.set_xlabel("iteration")
    ax.set_ylabel("cumulative score (earlier iterations matched or beaten)")
    ax.set_title("Iterative improvement")
    if x:
        ax.set_xticks(x)
        ax.legend(fontsize=6, ncol=2, loc="upper left")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()
