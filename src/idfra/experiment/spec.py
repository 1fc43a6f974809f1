"""The experiment spec: one TOML file that says what the paper's §IV compares.

A pydantic model: an unknown key or a bad value is an `InputError` that names the key
(``spec.toml: bloxnet.candidates: ...``), raised before any task starts. The file is read
as the JSON inputs are (`idfra.jsonfile`: UTF-8 only, bounded nesting and digits). Relative
paths in it (a target's ``blocks`` file, a ``manual:`` verdicts file) are read from the
spec's folder and kept absolute, so the experiment directory's copy of the spec means the
same from any working directory.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from idfra.config import BLOXNET_MAX_CANDIDATES as MAX_CANDIDATES
from idfra.config import BLOXNET_MAX_CORRECTIONS as MAX_CORRECTIONS
from idfra.config import DEFAULT_ITERATIONS, DEFAULT_MODEL, SPEC_SEED_LIMIT
from idfra.errors import ConfigError, InputError

Method = Literal["idfra", "bloxnet"]
METHODS: tuple[Method, ...] = ("idfra", "bloxnet")
PAPER = "paper"

# The paper's 15 targets (§IV) with the block set each was designed with.
PAPER_TARGETS: tuple[tuple[str, str], ...] = (
    ("Bridge", "bridge"),
    ("Burger", "burger"),
    ("Ceiling Fan", "ceilingfan"),
    ("Couch", "couch"),
    ("Dining Table Set", "dining"),
    ("Eiffel Tower", "eiffel_tower"),
    ("Giraffe", "giraffe"),
    ("House", "house"),
    ("Jungle", "jungle"),
    ("Piano", "piano"),
    ("Robot", "robot"),
    ("Shark", "shark"),
    ("Sheep", "sheep"),
    ("Ship", "ship"),
    ("Taj Mahal", "tajmahal"),
)
# Table II's six designs (§IV-C, after Blox-Net).
PAPER_FEASIBILITY_TARGETS = ("Giraffe", "House", "Jungle", "Robot", "Shark", "Taj Mahal")
PAPER_RUNS = 3  # Table I is averaged over three runs
PAPER_N = (5, 10, 15, 20)
PAPER_RECOGNITION_TRIALS = 3
PAPER_FEASIBILITY_TRIALS = 10
PAPER_CANDIDATES = 10  # Blox-Net's designs per prompt (its Fig. 3b)
DEFAULT_MAX_CONCURRENT_REQUESTS = 4
JUDGES = ("rules", "vlm")
MANUAL_JUDGE_PREFIX = "manual:"
BASE_KEY = "base"  # the validation context's folder that relative paths are read from


def _base(info: ValidationInfo) -> Path | None:
    context = info.context
    return context.get(BASE_KEY) if isinstance(context, dict) else None


def _http_url(value: str | None) -> str | None:
    from idfra.llm.secrets import redact_url
    from idfra.llm.server import is_http_url

    if value is None or is_http_url(value):
        return value
    raise ValueError(f"must be an http:// or https:// URL, got {redact_url(value)!r}")


def target_key(name: str) -> str:
    """How target names compare: case and spacing do not matter."""
    return " ".join(name.casefold().split())


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class TargetEntry(_Section):
    """A target and the block set it is designed with."""

    target: str = Field(min_length=1)
    blocks: str = Field(min_length=1)

    @field_validator("target", "blocks")
    @classmethod
    def _stripped(cls, value: str) -> str:
        value = value.strip()
        if not value:
            raise ValueError("must not be empty")
        return value

    @field_validator("blocks")
    @classmethod
    def _file_beside_the_spec(cls, value: str, info: ValidationInfo) -> str:
        base = _base(info)
        if base is None:
            return value
        beside = base / value
        if beside.is_file():
            return str(beside.resolve())
        if Path(value).is_absolute() or Path(value).suffix or len(Path(value).parts) > 1:
            raise ValueError(f"no block set file {value!r} (relative paths are read from {base})")
        return value  # a bundled set's name


class IdfraSettings(_Section):
    iterations: int = Field(default=DEFAULT_ITERATIONS, ge=1, le=100)
    gif: bool = True  # record a GIF per robot build


class BloxnetSettings(_Section):
    candidates: int = Field(default=PAPER_CANDIDATES, ge=1, le=MAX_CANDIDATES)
    corrections: int = Field(default=2, ge=0, le=MAX_CORRECTIONS)


class RecognitionSettings(_Section):
    n: list[int] = Field(default_factory=lambda: list(PAPER_N), min_length=1)
    trials: int = Field(default=PAPER_RECOGNITION_TRIALS, ge=1, le=100)
    model: str | None = None  # the evaluator; the designer's model when not given
    base_url: str | None = None  # the evaluator's server; the designer's when not given

    @field_validator("base_url")
    @classmethod
    def _http(cls, value: str | None) -> str | None:
        return _http_url(value)

    @field_validator("n")
    @classmethod
    def _list_lengths(cls, values: list[int]) -> list[int]:
        for value in values:
            if value < 2:
                raise ValueError(
                    f"each N must be at least 2 (the target and a distractor), got {value}"
                )
        if len(set(values)) != len(values):
            raise ValueError(f"each N once, got {values}")
        return values


class FeasibilitySettings(_Section):
    targets: list[str] | None = None  # None: the paper's six that the experiment has
    trials: int = Field(default=PAPER_FEASIBILITY_TRIALS, ge=1, le=1000)


class IterationsSettings(_Section):
    judge: str = "rules"  # "rules" | "vlm" | "manual:verdicts.csv"

    @field_validator("judge")
    @classmethod
    def _known_judge(cls, value: str, info: ValidationInfo) -> str:
        if value in JUDGES:
            return value
        file = value[len(MANUAL_JUDGE_PREFIX) :].strip()
        if value.startswith(MANUAL_JUDGE_PREFIX) and file:
            base = _base(info)
            if base is not None and not Path(file).is_absolute():
                return f"{MANUAL_JUDGE_PREFIX}{(base / file).resolve()}"
            return value
        raise ValueError(f'must be "rules", "vlm" or "manual:FILE.csv", got {value!r}')

    @property
    def manual_file(self) -> Path | None:
        if not self.judge.startswith(MANUAL_JUDGE_PREFIX):
            return None
        return Path(self.judge[len(MANUAL_JUDGE_PREFIX) :].strip())


class ExperimentSpec(_Section):
    """What an experiment runs: targets × methods × runs, the agents, and the evaluation."""

    name: str = "experiment"
    targets: Literal["paper"] | list[str | TargetEntry] = "paper"
    methods: list[Method] = Field(default_factory=lambda: list(METHODS), min_length=1)
    runs: int = Field(default=PAPER_RUNS, ge=1, le=100)
    seed: int = 0  # 0 <= seed < SPEC_SEED_LIMIT
    agent: Literal["llm", "offline"] = "llm"
    model: str = DEFAULT_MODEL
    base_url: str | None = None
    max_concurrent_requests: int = Field(default=DEFAULT_MAX_CONCURRENT_REQUESTS, ge=1, le=256)
    max_cost_usd: float | None = Field(default=None, gt=0)  # the cost guard; None: no cap
    # frozen sections: one default instance is safe to share
    idfra: IdfraSettings = IdfraSettings()
    bloxnet: BloxnetSettings = BloxnetSettings()
    recognition: RecognitionSettings = RecognitionSettings()
    feasibility: FeasibilitySettings = FeasibilitySettings()
    iterations: IterationsSettings = IterationsSettings()

    @field_validator("seed")
    @classmethod
    def _seed_range(cls, value: int) -> int:
        if not 0 <= value < SPEC_SEED_LIMIT:
            raise ValueError(f"must be at least 0 and below 2**32, got {value}")
        return value

    @field_validator("base_url")
    @classmethod
    def _http(cls, value: str | None) -> str | None:
        return _http_url(value)

    @field_validator("methods")
    @classmethod
    def _methods_once(cls, values: list[Method]) -> list[Method]:
        if len(set(values)) != len(values):
            raise ValueError(f"each method once, got {values}")
        return values

    @field_validator("targets")
    @classmethod
    def _some_targets(cls, value: Any) -> Any:
        if isinstance(value, list) and not value:
            raise ValueError('name at least one target, or "paper"')
        return value

    @model_validator(mode="after")
    def _resolvable(self) -> ExperimentSpec:
        # resolution raises InputError naming the key; pydantic would reword a ValueError
        self.target_entries()
        self.feasibility_targets()
        check_list_lengths(self)
        return self

    def target_entries(self) -> list[TargetEntry]:
        """Every target with its block set, in spec order.

        Raises:
            InputError: an unknown target or block set, or a target named twice.
        """
        from idfra.blocks import load_blockset

        if self.targets == PAPER:
            return [TargetEntry(target=t, blocks=b) for t, b in PAPER_TARGETS]
        entries: list[TargetEntry] = []
        seen: set[str] = set()
        for index, item in enumerate(self.targets):
            where = f"targets[{index}]"
            entry = item if isinstance(item, TargetEntry) else _paper_or_bundled(item, where)
            try:
                load_blockset(entry.blocks)
            except InputError as exc:
                raise InputError(f"{where}.blocks: unknown block set ({exc})") from None
            if target_key(entry.target) in seen:
                raise InputError(f"{where}: target {entry.target!r} is named twice")
            seen.add(target_key(entry.target))
            entries.append(entry)
        return entries

    def feasibility_targets(self) -> list[TargetEntry]:
        """The targets of Table II (each with its own block set)."""
        by_key = {target_key(e.target): e for e in self.target_entries()}
        if self.feasibility.targets is None:
            keys = [target_key(t) for t in PAPER_FEASIBILITY_TARGETS]
            return [by_key[k] for k in keys if k in by_key]
        chosen = []
        for index, name in enumerate(self.feasibility.targets):
            entry = by_key.get(target_key(name))
            if entry is None:
                raise InputError(
                    f"feasibility.targets[{index}]: {name!r} is not one of the experiment's targets"
                )
            chosen.append(entry)
        return chosen

    @property
    def evaluator_model(self) -> str:
        return self.recognition.model or self.model

    @property
    def evaluator_base_url(self) -> str | None:
        return self.recognition.base_url or self.base_url


def _paper_or_bundled(name: str, where: str) -> TargetEntry:
    """A target named alone: a paper target, or one whose name is a bundled block set."""
    from idfra.blocks import bundled_names

    name = name.strip()
    if not name:
        raise InputError(f"{where}: the target name is empty")
    for target, blocks in PAPER_TARGETS:
        if target_key(target) == target_key(name):
            return TargetEntry(target=name, blocks=blocks)
    set_name = "_".join(target_key(name).split())
    if set_name in bundled_names():
        return TargetEntry(target=name, blocks=set_name)
    known = ", ".join(t for t, _ in PAPER_TARGETS)
    raise InputError(
        f"{where}: unknown target {name!r}: name a paper target ({known}) or give its block "
        f'set: {{target = "{name}", blocks = "SET"}}'
    )


def _key_of(location: tuple[int | str, ...]) -> str:
    key = ""
    for part in location:
        if isinstance(part, int):
            key += f"[{part}]"
        elif part in ("str", "TargetEntry", "list[union[str,TargetEntry]]", "literal['paper']"):
            continue  # pydantic's names of union branches, not keys
        else:
            key += f".{part}" if key else str(part)
    return key or "(top level)"


def parse_spec(
    data: Mapping[str, Any], *, source: str = "spec", base: Path | None = None
) -> ExperimentSpec:
    """A spec from parsed TOML; errors name ``source`` and the key.

    Args:
        base: The folder relative paths are read from (the spec file's); None: as given.
    """
    context = {BASE_KEY: Path(base).resolve()} if base is not None else None
    try:
        return ExperimentSpec.model_validate(dict(data), context=context)
    except InputError as exc:
        raise InputError(f"{source}: {exc}") from None
    except ValidationError as exc:
        error = _most_specific(exc)
        key = _key_of(tuple(error["loc"]))
        if error["type"] == "extra_forbidden":
            raise InputError(f"{source}: {key}: unknown key") from None
        message = str(error["msg"]).removeprefix("Value error, ")
        raise InputError(f"{source}: {key}: {message}") from None


def _most_specific(exc: ValidationError) -> Any:
    errors = exc.errors()
    unknown = [e for e in errors if e["type"] == "extra_forbidden"]
    return unknown[0] if unknown else max(errors, key=lambda e: len(e["loc"]))


def load_spec(path: Path) -> ExperimentSpec:
    """Read and validate a spec file; relative paths in it are read from its folder.

    Raises:
        InputError: unreadable, not UTF-8 TOML, an unknown key or a bad value (naming the
            key), or a ``manual:`` verdicts file that is missing or lacks its columns.
    """
    from idfra.jsonfile import read_toml_file

    data = read_toml_file(Path(path))
    spec = parse_spec(data, source=str(path), base=Path(path).parent)
    check_verdicts_file(spec)
    return spec


def check_verdicts_file(spec: ExperimentSpec) -> None:
    """A ``manual:`` judge's file exists and holds well-formed verdicts (before any task).

    Raises:
        InputError: naming ``iterations.judge`` or the file (and its line).
    """
    from idfra.experiment.results.fig5 import ManualJudge

    manual = spec.iterations.manual_file
    if manual is not None:
        ManualJudge(manual)


def check_model_access(spec: ExperimentSpec, env: Mapping[str, str] | None = None) -> None:
    """``agent = "llm"`` needs a key or a server before any task starts.

    Raises:
        ConfigError: naming the ``agent`` key.
    """
    env = os.environ if env is None else env
    if spec.agent != "llm":
        return
    if env.get("OPENAI_API_KEY", "").strip() or spec.base_url or env.get("OPENAI_BASE_URL"):
        return
    raise ConfigError(
        'agent: "llm" needs a model server: set OPENAI_API_KEY, or give base_url in the spec '
        '(or OPENAI_BASE_URL); or use agent = "offline"'
    )


def evaluator_configured(spec: ExperimentSpec, env: Mapping[str, str] | None = None) -> bool:
    """Whether Table I (and the vlm judge) can ask a model."""
    env = os.environ if env is None else env
    return bool(
        env.get("OPENAI_API_KEY", "").strip()
        or spec.evaluator_base_url
        or env.get("OPENAI_BASE_URL", "").strip()
    )


def check_list_lengths(spec: ExperimentSpec) -> None:
    """Every N of Table I fits the distractor pool of every target.

    Raises:
        InputError: naming ``recognition.n[i]``.
    """
    from idfra.evaluation.distractors import distractor_pool

    pools = [(entry, len(distractor_pool(entry.target))) for entry in spec.target_entries()]
    for index, n in enumerate(spec.recognition.n):
        for entry, available in pools:
            if n - 1 > available:
                raise InputError(
                    f"recognition.n[{index}]: N = {n} needs {n - 1} distractors but the pool "
                    f"has {available} for {entry.target!r}"
                )
