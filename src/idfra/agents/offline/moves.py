"""Design moves the offline Replanner searches over, each a plan in, candidate plans out.

- add a part from unused blocks (ears, a tail, a chimney...), where the shape spec says;
- swap a block for another type of the set;
- resize a part: one more block on top of it, or one fewer;
- move a part along its support;
- change the archetype's variant (the Designer's other compositions).

Moves only propose: heights are re-seated from the supports ("snap") and every candidate
is left to the check. Each names the plan steps it changed, so a lesson about how such a
block failed before can rule it out.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from idfra.agents.offline.diagnosis import free_counts
from idfra.agents.offline.orientations import Part
from idfra.agents.offline.repairs import dependents, drop, orientations, shift_group, snap
from idfra.agents.offline.scene import GAP_MM, make_block
from idfra.blocks import BlockSet, BlockType
from idfra.geometry import resolve_heights
from idfra.plan import AssemblyPlan, PlacedBlock
from idfra.shape import PartSpec, ShapeSpec, fits
from idfra.shape.spec import TABLE

ADD = "add part"
SWAP = "swap block"
RESIZE = "resize part"
MOVE = "move along support"
VARIANT = "change variant"
MOVE_KINDS = (ADD, SWAP, RESIZE, MOVE, VARIANT)

# a moved part shifts this far along its support
MOVE_STEP_MM = 8.0
# a detail's centre stays this far inside the edge of what it rests on
EDGE_INSET_MM = 4.0
# parts that grow by stacking: the main ones (no "add") and those added on top
STACKABLE = (None, "top")


@dataclass(frozen=True)
class Move:
    """One candidate: what was done, the plan it gives, the steps it changed."""

    kind: str
    label: str
    plan: AssemblyPlan
    changed: tuple[int, ...]

    def to_json(self) -> dict[str, object]:
        return {
            "kind": self.kind,
            "label": self.label,
            "changed_steps": [i + 1 for i in self.changed],
        }


def part_steps(plan: AssemblyPlan, spec: ShapeSpec, part: str) -> list[int]:
    """Plan indices of the blocks a part's words name."""
    return [i for i, b in enumerate(plan.blocks) if (p := spec.part_of(b.name)) and p.name == part]


def free_types(plan: AssemblyPlan, blockset: BlockSet) -> list[tuple[BlockType, int]]:
    free = free_counts(resolve_heights(plan), blockset)
    return [(t, free[t.key]) for t in blockset.types if free[t.key] > 0]


def _upright(t: BlockType) -> Part:
    """The type as it comes (no re-orientation for the robot)."""
    return orientations(t)[0]


def _with_block(plan: AssemblyPlan, block: PlacedBlock, at: int | None = None) -> AssemblyPlan:
    blocks = list(plan.blocks)
    blocks.insert(len(blocks) if at is None else at, block)
    return snap(plan.model_copy(update={"blocks": blocks}))


def _top_block(plan: AssemblyPlan, steps: list[int]) -> int:
    resolved = resolve_heights(plan).blocks
    return max(steps, key=lambda i: (resolved[i].position.z or 0.0) + resolved[i].extents_mm[2] / 2)


def _spots(anchor: PlacedBlock, part: Part, where: str) -> list[list[tuple[float, float]]]:
    """Where a detail goes on (or beside) an anchor block: lists of centres, one per try."""
    ax, ay = anchor.position.x, anchor.position.y
    hx, hy, _ = (e / 2.0 for e in anchor.extents_mm)
    bx, by = part.dx / 2.0, part.dy / 2.0
    end_x = max(0.0, hx - bx - EDGE_INSET_MM)
    end_y = max(0.0, hy - by - EDGE_INSET_MM)
    if where == "sides":
        pair = max(end_y, by + GAP_MM / 2.0)
        return [[(ax, ay - pair), (ax, ay + pair)], [(ax, ay)]]
    if where == "front":
        return [[(ax + end_x, ay)]]
    if where == "back":
        return [[(ax - end_x, ay)]]
    if where == "corner":
        return [[(ax + sx * end_x, ay + sy * end_y)] for sx in (1, -1) for sy in (1, -1)]
    if where == "beside":
        off_x, off_y = hx + GAP_MM + bx, hy + GAP_MM + by
        return [[(ax, ay - off_y)], [(ax, ay + off_y)], [(ax - off_x, ay)], [(ax + off_x, ay)]]
    return [[(ax, ay)]]


def add_part(plan: AssemblyPlan, blockset: BlockSet, spec: ShapeSpec, part: PartSpec) -> list[Move]:
    """The part made of unused blocks, at each spot its spec allows."""
    if part.add is None:
        return []
    anchors = [o for o in part.on if o != TABLE]
    anchor_steps = [i for o in anchors for i in part_steps(plan, spec, o)]
    if not anchor_steps:
        return []
    resolved = resolve_heights(plan)
    anchor = resolved.blocks[_top_block(resolved, anchor_steps)]
    word = part.words[0]
    moves = []
    for t, n in free_types(resolved, blockset):
        if not fits(t, part.fit):
            continue
        shape = _upright(t)
        for spot in _spots(anchor, shape, part.add):
            if len(spot) > n:
                continue
            blocks = list(resolved.blocks)
            for k, (x, y) in enumerate(spot):
                name = f"{word} {k + 1}" if len(spot) > 1 else word
                blocks.append(make_block(shape, x, y, None, 0.0, name, anchor.color))
            candidate = snap(resolved.model_copy(update={"blocks": blocks}))
            new = tuple(range(len(resolved.blocks), len(blocks)))
            where = f"({spot[0][0]:.0f}, {spot[0][1]:.0f})"
            label = f"add the {part.name}: {len(spot)} x {t.label} on the {anchor.name} at {where}"
            moves.append(Move(ADD, label, candidate, new))
    return moves


def swap_block(plan: AssemblyPlan, blockset: BlockSet, index: int) -> list[Move]:
    """Block ``index`` as each other free type, standing as that type comes."""
    resolved = resolve_heights(plan)
    block = resolved.blocks[index]
    moves = []
    for t, _ in free_types(resolved, blockset):
        shape = _upright(t)
        if sorted(shape.dims) == sorted(block.extents_mm) and t.shape is block.shape:
            continue
        new = make_block(
            shape, block.position.x, block.position.y, None, block.yaw, block.name, block.color
        )
        blocks = list(resolved.blocks)
        blocks[index] = new
        label = f"swap step {index + 1} ({block.name}) for a {t.label}"
        moves.append(
            Move(SWAP, label, snap(resolved.model_copy(update={"blocks": blocks})), (index,))
        )
    return moves


def resize_part(
    plan: AssemblyPlan, blockset: BlockSet, spec: ShapeSpec, part: PartSpec
) -> list[Move]:
    """The part one block taller (a free block stacked on its top, what stood on it
    lifted), and one block shorter (its top block dropped) when it has more than one.
    Parts that sit side by side (ears, seats, a corner chimney) do not grow by stacking."""
    steps = part_steps(plan, spec, part.name)
    if not steps:
        return []
    resolved = resolve_heights(plan)
    top = _top_block(resolved, steps)
    block = resolved.blocks[top]
    moves = []
    stackable = part.add in STACKABLE
    for t, _ in free_types(resolved, blockset) if stackable else []:
        shape = _upright(t)
        if shape.dx > block.extents_mm[0] + 1e-6 or shape.dy > block.extents_mm[1] + 1e-6:
            continue  # no wider than the block it stands on
        new = make_block(
            shape, block.position.x, block.position.y, None, 0.0, block.name, block.color
        )
        candidate = _with_block(resolved, new, at=top + 1)
        label = f"extend the {part.name} with a {t.label} on step {top + 1}"
        moves.append(Move(RESIZE, label, candidate, (top + 1,)))
    if len(steps) > 1:
        kept = snap(drop(resolved, [top]))
        above = tuple(sorted(i - 1 if i > top else i for i in dependents(resolved, top)))
        label = f"shorten the {part.name}: drop step {top + 1} ({block.name})"
        moves.append(Move(RESIZE, label, kept, above))
    return moves


def move_part(plan: AssemblyPlan, spec: ShapeSpec, part: PartSpec) -> list[Move]:
    """The part's lowest block (and what rests on it) shifted along what it rests on."""
    steps = part_steps(plan, spec, part.name)
    if not steps or part.on == (TABLE,):
        return []
    resolved = resolve_heights(plan)
    lowest = min(steps, key=lambda i: resolved.blocks[i].position.z or 0.0)
    group = (lowest, *sorted(dependents(resolved, lowest)))
    moves = []
    for dx, dy in ((MOVE_STEP_MM, 0), (-MOVE_STEP_MM, 0), (0, MOVE_STEP_MM), (0, -MOVE_STEP_MM)):
        candidate = shift_group(resolved, lowest, dx, dy)
        label = f"move the {part.name} by ({dx:+.0f}, {dy:+.0f}) mm along its support"
        moves.append(Move(MOVE, label, candidate, group))
    return moves


def change_variant(
    plan: AssemblyPlan, designs: Callable[[], list[tuple[str, AssemblyPlan]]]
) -> list[Move]:
    """The Designer's other compositions of the archetype (each a whole new plan)."""
    current = [b.to_json() for b in resolve_heights(plan).blocks]
    moves = []
    for label, design in designs():
        if [b.to_json() for b in resolve_heights(design).blocks] == current:
            continue
        moves.append(
            Move(VARIANT, f"change to variant {label}", design, tuple(range(len(design.blocks))))
        )
    return moves
