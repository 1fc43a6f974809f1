"""The VLM recognition test (paper §IV-B, Table I): does a model name the design?

A trial shows the model one image and the target mixed with ``K`` distractors, and asks for
all ``K + 1`` names ranked by how well the image matches. Unlike the authors' script
(reference §7, §9 item 40) the sample is seeded, the target is never its own distractor, the
PNG is sent as a PNG, the temperature is 0 unless asked otherwise, there are several trials
per image, and the answer must be a permutation of the names shown (else it is re-asked).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

from pydantic import BaseModel, model_validator

from idfra.config import (
    RECOGNITION_DISTRACTORS,
    RECOGNITION_IMAGE_DETAIL,
    RECOGNITION_TEMPERATURE,
    RECOGNITION_TRIALS,
    ImageDetail,
)
from idfra.errors import InputError, LLMAnswerError
from idfra.evaluation.distractors import normalise, sample_candidates

if TYPE_CHECKING:
    import numpy as np

    from idfra.llm import LLMClient

STAGE = "evaluate.recognition"
DEFAULT_DISTRACTORS = RECOGNITION_DISTRACTORS
DEFAULT_TRIALS = RECOGNITION_TRIALS
DEFAULT_TEMPERATURE = RECOGNITION_TEMPERATURE
DEFAULT_IMAGE_DETAIL = RECOGNITION_IMAGE_DETAIL

SYSTEM_PROMPT = (
    "You are an expert at recognising objects and structures in images, including simple "
    "models built from toy blocks."
)
USER_PROMPT = (
    "The image shows a structure built from blocks. Rank every name of this list by how well "
    "the image matches it, best match first:\n{names}\n\n"
    'Answer with only a JSON object {{"ranking": [names]}} that holds every name of the list '
    "exactly once, spelled as given."
)


class Ranking(BaseModel):
    """The model's answer: the names, best match first."""

    ranking: list[str]
    names: ClassVar[tuple[str, ...]] = ()  # the names shown; set per trial by ranking_schema

    @model_validator(mode="after")
    def _is_permutation(self) -> Ranking:
        canonical = {normalise(name): name for name in self.names}
        seen: list[str] = []
        unknown: list[str] = []
        for name in self.ranking:
            match = canonical.get(normalise(name))
            if match is None:
                unknown.append(name)
            else:
                seen.append(match)
        problems = []
        if unknown:
            problems.append(f"names not in the list: {json.dumps(unknown)}")
        repeated = sorted({name for name in seen if seen.count(name) > 1})
        if repeated:
            problems.append(f"names given more than once: {json.dumps(repeated)}")
        left_out = [name for name in self.names if name not in seen]
        if left_out:
            problems.append(f"names left out: {json.dumps(left_out)}")
        if problems:
            raise ValueError(
                "the ranking must hold every name of the list exactly once; " + "; ".join(problems)
            )
        self.ranking = seen  # spelled as shown
        return self


def ranking_schema(names: list[str]) -> type[Ranking]:
    """A `Ranking` that accepts exactly a permutation of ``names``."""
    return type("Ranking", (Ranking,), {"names": tuple(names)})


class Trial(BaseModel):
    """One ranking of one image."""

    trial: int
    candidates: list[str]  # as shown to the model
    ranking: list[str] | None  # None: no valid answer after the re-asks
    target_rank: int | None  # 1 = best
    error: str | None = None


class ImageRecognition(BaseModel):
    """The recognition figures of one image over its trials."""

    image: str
    source: str  # what the user named: the image or the run directory
    target: str
    distractors: int
    trials: list[Trial]
    top1_rate: float | None  # fraction of valid trials with the target first
    mean_rank: float | None
    relative_rank: float | None  # mean rank / (K + 1), as the paper's Table I
    failed_trials: int = 0


def trial_rng(seed: int, trial: int) -> np.random.Generator:
    """The sample of a trial depends on the seed and the trial only, not on the image, so
    two designs of one target are ranked against the same lists."""
    import numpy as np

    return np.random.default_rng([seed, trial])


def recognise(
    client: LLMClient,
    image: Path,
    target: str,
    *,
    distractors: int = DEFAULT_DISTRACTORS,
    trials: int = DEFAULT_TRIALS,
    seed: int = 0,
    temperature: float = DEFAULT_TEMPERATURE,
    detail: ImageDetail = DEFAULT_IMAGE_DETAIL,
    source: str | None = None,
    say: Callable[[str], None] = lambda message: None,
) -> ImageRecognition:
    """Rank ``image`` against ``trials`` seeded lists of the target and ``distractors`` names.

    Raises:
        InputError: an unreadable image, an empty target, too many distractors.
        LLMError: the server failed (an answer that stays invalid only fails its trial).
    """
    from idfra.llm import system_message, user_message

    if trials < 1:
        raise InputError(f"--trials must be at least 1, got {trials}")
    image_message = user_message("", images=[image], detail=detail)  # fails early if unreadable
    image_parts = image_message["content"][1:]
    done: list[Trial] = []
    for index in range(trials):
        names = sample_candidates(target, distractors, trial_rng(seed, index))
        prompt = USER_PROMPT.format(names=json.dumps(names))
        messages = [
            system_message(SYSTEM_PROMPT),
            {"role": "user", "content": [{"type": "text", "text": prompt}, *image_parts]},
        ]
        try:
            answer, _ = client.ask_json(
                messages,
                ranking_schema(names),
                stage=STAGE,
                temperature=temperature,
                sample_key=index,
            )
        except LLMAnswerError as exc:
            done.append(
                Trial(trial=index, candidates=names, ranking=None, target_rank=None, error=str(exc))
            )
            say(f"{image}: trial {index + 1}/{trials}: no valid ranking")
            continue
        rank = answer.ranking.index(target) + 1
        done.append(Trial(trial=index, candidates=names, ranking=answer.ranking, target_rank=rank))
        say(f"{image}: trial {index + 1}/{trials}: {target!r} ranked {rank} of {len(names)}")
    return summarise(image, target, distractors, done, source=source)


def summarise(
    image: Path, target: str, distractors: int, trials: list[Trial], *, source: str | None = None
) -> ImageRecognition:
    """Top-1 rate, mean and relative rank over the trials that got a valid ranking."""
    ranks = [t.target_rank for t in trials if t.target_rank is not None]
    count = len(ranks)
    return ImageRecognition(
        image=str(image),
        source=source or str(image),
        target=target,
        distractors=distractors,
        trials=trials,
        top1_rate=round(sum(r == 1 for r in ranks) / count, 4) if count else None,
        mean_rank=round(sum(ranks) / count, 4) if count else None,
        relative_rank=round(sum(ranks) / count / (distractors + 1), 4) if count else None,
        failed_trials=len(trials) - count,
    )


def resolve_image(source: Path) -> tuple[Path, str | None]:
    """An image file as given, or a run directory's selected render (an ``idfra run`` or an
    ``idfra bloxnet`` directory); plus the run's target."""
    from idfra.evaluation.runs import selected_design

    if source.is_dir():
        design = selected_design(source)
        if design.render is None:
            raise InputError(f"{source}: the selected design has no render.png")
        return design.render, design.target
    if not source.is_file():
        raise InputError(f"{source}: no such image or run directory")
    return source, None
