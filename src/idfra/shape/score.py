"""The shape score: how much of what a good design has, the build as it stands has.

A rule-based proxy for resemblance, not a judgement of looks. Each part scores the share
of its expected blocks that stand in place, halved when its lowest blocks do not rest on
what the spec says; each proportion scores 1 inside its range and falls to 0 at
``PROPORTION_FALLOFF`` times outside it. The score is the weighted mean, 0 to 1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

from idfra.blocks import BlockType, Shape, format_mm
from idfra.shape.poses import BuiltBlock
from idfra.shape.spec import ALL, TABLE, PartSpec, ShapeSpec

# a bottom within this of a top (or of the table) rests on it, as built
REST_TOL_MM = 6.0
# horizontal overlap (mm) two boxes need for one to rest on the other
REST_OVERLAP_MM = 2.0
# a part whose lowest blocks rest elsewhere keeps this share of its score
MISPLACED_SHARE = 0.5
# weight of an optional part against a required one (1) and a proportion (1)
OPTIONAL_WEIGHT = 0.3
# a proportion this many times outside its range scores 0
PROPORTION_FALLOFF = 2.0
# the largest side of a "small" block (a detail: ears, tail, chimney)
SMALL_MAX_MM = 30.0


@dataclass(frozen=True)
class PartScore:
    name: str
    score: float
    expected: int
    found: int
    in_place: int
    rests_on: str  # what it should rest on, "|" between alternatives
    rests_ok: bool | None  # None: no block of it stands in place
    optional: bool


@dataclass(frozen=True)
class ProportionScore:
    name: str
    of: str
    per: str
    value: float | None
    range: tuple[float, float]
    score: float


@dataclass(frozen=True)
class ShapeScore:
    archetype: str
    score: float
    parts: tuple[PartScore, ...]
    proportions: tuple[ProportionScore, ...]
    unmatched: tuple[str, ...]  # block names no part claims

    def breakdown(self) -> dict[str, object]:
        """``feedback.json``'s ``shape_breakdown``."""
        return {
            "archetype": self.archetype,
            "parts": {
                p.name: {k: v for k, v in asdict(p).items() if k != "name"} for p in self.parts
            },
            "proportions": {
                q.name: {
                    "of": q.of,
                    "per": q.per,
                    "value": q.value,
                    "range": list(q.range),
                    "score": q.score,
                }
                for q in self.proportions
            },
            "unmatched_blocks": list(self.unmatched),
        }


def _overlap(a: BuiltBlock, b: BuiltBlock, axis: int) -> float:
    (a0, a1), (b0, b1) = a.span(axis), b.span(axis)
    return min(a1, b1) - max(a0, b0)


def rests_on(upper: BuiltBlock, lower: BuiltBlock) -> bool:
    return (
        abs(upper.bottom - lower.top) <= REST_TOL_MM
        and _overlap(upper, lower, 0) >= REST_OVERLAP_MM
        and _overlap(upper, lower, 1) >= REST_OVERLAP_MM
    )


def on_table(block: BuiltBlock) -> bool:
    return block.bottom <= REST_TOL_MM


def measure(blocks: Sequence[BuiltBlock], what: str) -> float | None:
    """A part's size as built: vertical span, x span, y span, highest top, or count."""
    if not blocks:
        return None
    if what == "count":
        return float(len(blocks))
    if what == "top":
        return max(b.top for b in blocks)
    if what == "height":
        return max(b.top for b in blocks) - min(b.bottom for b in blocks)
    axis = 0 if what == "length" else 1
    return max(b.span(axis)[1] for b in blocks) - min(b.span(axis)[0] for b in blocks)


def assign(spec: ShapeSpec, blocks: Sequence[BuiltBlock]) -> dict[str, list[BuiltBlock]]:
    """Each block to the first part its name names (all blocks, in place or not)."""
    parts: dict[str, list[BuiltBlock]] = {p.name: [] for p in spec.parts}
    for block in blocks:
        part = spec.part_of(block.name)
        if part is not None:
            parts[part.name].append(block)
    return parts


def _rests_ok(
    part: PartSpec, own: list[BuiltBlock], standing: dict[str, list[BuiltBlock]]
) -> bool | None:
    if not own:
        return None
    lowest = [b for b in own if not any(rests_on(b, o) for o in own if o is not b)]
    for block in lowest:
        ok = False
        for target in part.on:
            if target == TABLE:
                ok = on_table(block)
            else:
                ok = any(rests_on(block, o) for o in standing.get(target, []))
            if ok:
                break
        if not ok:
            return False
    return True


def _proportion_score(value: float | None, low: float, high: float) -> float:
    if value is None or not math.isfinite(value) or value <= 0:
        return 0.0
    if low <= value <= high:
        return 1.0
    bound = low if value < low else high
    return max(0.0, 1.0 - abs(math.log(value / bound)) / math.log(PROPORTION_FALLOFF))


def score_shape(spec: ShapeSpec, blocks: Sequence[BuiltBlock]) -> ShapeScore:
    """Score the blocks as they stand against what the spec says a good design has."""
    assigned = assign(spec, blocks)
    standing = {name: [b for b in own if b.in_place] for name, own in assigned.items()}
    part_scores = []
    for part in spec.parts:
        own = standing[part.name]
        presence = min(1.0, len(own) / part.count[0])
        ok = _rests_ok(part, own, standing)
        score = presence * (1.0 if ok else MISPLACED_SHARE) if own else 0.0
        part_scores.append(
            PartScore(
                part.name,
                round(score, 3),
                part.count[0],
                len(assigned[part.name]),
                len(own),
                "|".join(part.on),
                ok,
                part.optional,
            )
        )
    every = [b for b in blocks if b.in_place]
    proportion_scores = []
    for q in spec.proportions:
        values = []
        for part_name, what in (q.of, q.per):
            values.append(measure(every if part_name == ALL else standing[part_name], what))
        num, den = values
        value = num / den if num is not None and den else None
        proportion_scores.append(
            ProportionScore(
                q.name,
                ".".join(q.of),
                ".".join(q.per),
                None if value is None else round(value, 3),
                q.range,
                round(_proportion_score(value, *q.range), 3),
            )
        )
    # an absent optional part the Replanner cannot add (a piano's legs) costs nothing
    addable = {p.name: p.add is not None for p in spec.parts}
    weights = [
        (OPTIONAL_WEIGHT if addable[p.name] or p.found else 0.0) if p.optional else 1.0
        for p in part_scores
    ]
    total = sum(w * p.score for w, p in zip(weights, part_scores, strict=True))
    total += sum(q.score for q in proportion_scores)
    mean = total / (sum(weights) + len(proportion_scores))
    unmatched = tuple(b.name for b in blocks if spec.part_of(b.name) is None)
    return ShapeScore(
        spec.archetype, round(mean, 3), tuple(part_scores), tuple(proportion_scores), unmatched
    )


# --- what a block can make -------------------------------------------------------------------


def fits(t: BlockType, fit: str) -> bool:
    """Can a block type make a part of this kind ("small", "post", "slab", "any")?"""
    x, y, z = t.extents_mm
    if fit == "small":
        return max(x, y, z) <= SMALL_MAX_MM and max(x, y, z) <= 2.0 * min(x, y, z)
    if fit == "post":
        return z >= 1.5 * max(x, y)
    if fit == "slab":
        return z <= 0.6 * min(x, y)
    return True


def block_noun(t: BlockType, count: int) -> str:
    """``2 unused 25 mm cubes``-style words for a block type."""
    x, y, z = t.extents_mm
    plural = "s" if count != 1 else ""
    if t.shape is Shape.CUBOID and max(x, y, z) - min(x, y, z) < 1e-6:
        return f"{format_mm(x)} mm cube{plural}"
    if t.shape is Shape.CYLINDER:
        return f"{format_mm(x)} mm x {format_mm(z)} mm cylinder{plural}"
    return f"{t.label.removesuffix('-cuboid')} block{plural}"


# --- suggestions -------------------------------------------------------------------------------


def _part_words(measured: str) -> str:
    part, what = measured.split(".")
    return f"the whole build's {what}" if part == ALL else f"the {part} {what}"


def suggestions(
    result: ShapeScore, spec: ShapeSpec, target: str, free: Sequence[tuple[BlockType, int]] = ()
) -> list[str]:
    """Concrete advice from a breakdown, worst first: absent and fallen parts, parts
    resting on the wrong thing, proportions out of range, details free blocks could make.

    Args:
        free: block types with how many of each the plan leaves unused.
    """
    out: list[str] = []
    for part in result.parts:
        want = spec.part(part.name)
        if want is None or (part.optional and part.in_place == 0 and part.found == 0):
            continue
        if part.found == 0:
            out.append(f"add the {part.name}: no block of the plan is named for it")
        elif part.in_place < part.found:
            out.append(
                f"steady the {part.name}: {part.found - part.in_place} of its {part.found} "
                "blocks toppled or dropped in the build"
            )
        elif part.in_place < part.expected:
            out.append(
                f"extend the {part.name}: {part.in_place} block(s), a good design has "
                f"{part.expected} or more"
            )
        if part.rests_ok is False:
            on = " or the ".join(part.rests_on.split("|"))
            out.append(f"rest the {part.name} on the {on}: as built it does not")
    for q in result.proportions:
        if q.score >= 1.0 or q.value is None:
            continue
        low, high = q.range
        out.append(
            f"{_part_words(q.of)} is {q.value:.1f}x {_part_words(q.per)}; "
            f"a {target}'s is {low:g}-{high:g}x"
        )
    for part in result.parts:
        want = spec.part(part.name)
        if want is None or not part.optional or part.in_place > 0 or want.add is None:
            continue
        usable = [(t, n) for t, n in free if n > 0 and fits(t, want.fit)]
        if usable:
            t, n = max(usable, key=lambda item: item[1])
            out.append(f"{n} unused {block_noun(t, n)} could make the {part.name}")
    return out
