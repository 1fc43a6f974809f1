"""Hypothesis strategies for idfra's inputs: plans, block sets, config files, model replies.

Each input comes valid, or made invalid by one mutation whose place is known, so a
property can check that the error names it. Mutations change a field's type, push a number
out of its physical bounds, delete a required field, or damage the file itself (its
encoding, its nesting, its size).
"""

from __future__ import annotations

import codecs
import copy
import json
import math
import os
from dataclasses import dataclass
from typing import Any

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from idfra.config import (
    MAX_BLOCK_DIMENSION_MM,
    MAX_BLOCKS_PER_TYPE,
    MAX_POSITION_MM,
    MIN_BLOCK_DIMENSION_MM,
)

SUITE_EXAMPLES = 300  # per property in `make test`; benchmarks/fuzz.py sets the variable below
EXAMPLES_ENV = "IDFRA_FUZZ_EXAMPLES"
FUZZ = settings(
    max_examples=int(os.environ.get(EXAMPLES_ENV, SUITE_EXAMPLES)),
    deadline=None,  # the shared machine's timing varies; pytest's timeout bounds a test
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    print_blob=True,
    # the suite draws the same examples on every run, so CI is decided by the code, not by
    # chance; benchmarks/fuzz.py (which sets the variable above) explores at random
    derandomize=EXAMPLES_ENV not in os.environ,
)

# --- valid values ---------------------------------------------------------------------------
dimension = st.floats(
    min_value=MIN_BLOCK_DIMENSION_MM, max_value=MAX_BLOCK_DIMENSION_MM, allow_nan=False
)
coordinate = st.floats(min_value=-MAX_POSITION_MM, max_value=MAX_POSITION_MM, allow_nan=False)
yaw = st.floats(allow_nan=False, allow_infinity=False)
unit = st.floats(min_value=0.0, max_value=1.0)
name = st.text(max_size=30)
small_int = st.integers(min_value=1, max_value=400)

WRONG_TYPES = st.sampled_from([None, True, False, "", "twelve", [], [1], {}, {"x": 1}])
OUT_OF_BOUNDS_DIMENSION = st.one_of(
    st.sampled_from([0, -1, -0.0, 1e308, -1e308, MAX_BLOCK_DIMENSION_MM * 1.001]),
    st.sampled_from([5e-324, 1e-300, 1e-4, 0.5, MIN_BLOCK_DIMENSION_MM * 0.999]),
    st.floats(min_value=0.0, max_value=MIN_BLOCK_DIMENSION_MM, exclude_max=True),
    st.floats(min_value=MAX_BLOCK_DIMENSION_MM * 1.001, max_value=1e308),
    st.floats(max_value=0.0, allow_nan=False, allow_infinity=False),
)
OUT_OF_BOUNDS_COORDINATE = st.one_of(
    st.sampled_from([1e308, -1e308, MAX_POSITION_MM * 1.001, -MAX_POSITION_MM * 1.001]),
    st.floats(min_value=MAX_POSITION_MM * 1.001, max_value=1e308),
    st.floats(max_value=-MAX_POSITION_MM * 1.001, min_value=-1e308),
)


@st.composite
def cuboid_block(draw: st.DrawFn, *, with_z: bool | None = None) -> dict[str, Any]:
    z = draw(st.booleans()) if with_z is None else with_z
    position: dict[str, float] = {"x": draw(coordinate), "y": draw(coordinate)}
    if z:
        position["z"] = draw(coordinate)
    return {
        "name": draw(name),
        "shape": "cuboid",
        "dimensions": {"x": draw(dimension), "y": draw(dimension), "z": draw(dimension)},
        "color": draw(st.lists(unit, min_size=3, max_size=4)),
        "position": position,
        "yaw": draw(yaw),
    }


@st.composite
def cylinder_block(draw: st.DrawFn) -> dict[str, Any]:
    block = draw(cuboid_block())
    block["shape"] = "cylinder"
    block["dimensions"] = {"radius": draw(dimension), "height": draw(dimension)}
    return block


placed_block = st.one_of(cuboid_block(), cylinder_block())


@st.composite
def plan_data(draw: st.DrawFn, max_blocks: int = 8) -> Any:
    """A valid plan as decoded JSON: a list of blocks, or an object with a target."""
    blocks = draw(st.lists(placed_block, max_size=max_blocks))
    if draw(st.booleans()):
        return blocks
    return {"target": draw(st.none() | name), "blocks": blocks}


# --- invalid plans ----------------------------------------------------------------------------
@dataclass(frozen=True)
class BrokenPlan:
    """A plan with one wrong field: `data` is what the file holds."""

    data: Any
    index: int  # the block that is wrong
    field: str  # the field the error must name ("dimensions.x", "color", ...)


def _blocks(data: Any) -> list[dict[str, Any]]:
    return data if isinstance(data, list) else data["blocks"]


@st.composite
def broken_plan(draw: st.DrawFn) -> BrokenPlan:
    data = copy.deepcopy(draw(plan_data(max_blocks=4)))
    blocks = _blocks(data)
    if not blocks:
        blocks.append(draw(placed_block))
    index = draw(st.integers(min_value=0, max_value=len(blocks) - 1))
    block = blocks[index]
    dims = sorted(block["dimensions"])
    axis = draw(st.sampled_from(["x", "y"] + (["z"] if "z" in block["position"] else [])))
    kind = draw(
        st.sampled_from(
            ["dimension type", "dimension bound", "dimension gone", "coordinate type",
             "coordinate bound", "yaw type", "yaw infinite", "color type", "color item",
             "shape"]
        )
    )  # fmt: skip
    if kind == "dimension type":
        field = draw(st.sampled_from(dims))
        block["dimensions"][field] = draw(WRONG_TYPES.filter(lambda v: v is not None))
        return BrokenPlan(data, index, f"dimensions.{field}")
    if kind == "dimension bound":
        field = draw(st.sampled_from(dims))
        block["dimensions"][field] = draw(OUT_OF_BOUNDS_DIMENSION)
        return BrokenPlan(data, index, f"dimensions.{field}")
    if kind == "dimension gone":
        del block["dimensions"][draw(st.sampled_from(dims))]
        return BrokenPlan(data, index, "dimensions")
    if kind == "coordinate type":
        block["position"][axis] = draw(WRONG_TYPES)
        if block["position"][axis] is None and axis == "z":  # z may be left out
            block["position"][axis] = "up"
        return BrokenPlan(data, index, f"position.{axis}")
    if kind == "coordinate bound":
        block["position"][axis] = draw(OUT_OF_BOUNDS_COORDINATE)
        return BrokenPlan(data, index, f"position.{axis}")
    if kind == "yaw type":
        block["yaw"] = draw(WRONG_TYPES.filter(lambda v: v is not None))
        return BrokenPlan(data, index, "yaw")
    if kind == "yaw infinite":
        block["yaw"] = draw(st.sampled_from([math.inf, -math.inf, math.nan]))
        return BrokenPlan(data, index, "yaw")
    if kind == "color type":
        block["color"] = draw(st.sampled_from(["red", 1, {}, [], [0.5], [0, 0, 0, 0, 0]]))
        return BrokenPlan(data, index, "color")
    if kind == "color item":
        position = draw(st.integers(min_value=0, max_value=len(block["color"]) - 1))
        block["color"][position] = draw(
            st.sampled_from([None, {}, [], "0.5", True, -0.5, 300.0, math.nan])
        )
        return BrokenPlan(data, index, "color")
    block["shape"] = draw(st.sampled_from(["cone", "", "sphere", 3, None, []]))
    return BrokenPlan(data, index, "shape")


# --- block sets -------------------------------------------------------------------------------
@st.composite
def blockset_data(draw: st.DrawFn) -> dict[str, Any]:
    keys = draw(st.lists(st.text(min_size=1, max_size=20), min_size=1, max_size=5, unique=True))
    data: dict[str, Any] = {}
    for key in keys:
        if draw(st.booleans()):
            dims = {"x": draw(dimension), "y": draw(dimension), "z": draw(dimension)}
            shape = "cuboid"
        else:
            dims = {"radius": draw(dimension), "height": draw(dimension)}
            shape = "cylinder"
        count = draw(st.integers(min_value=0, max_value=MAX_BLOCKS_PER_TYPE))
        data[key] = {"shape": shape, "dimensions": dims, "number_available": count}
    return data


@dataclass(frozen=True)
class BrokenBlockSet:
    data: Any
    key: str
    field: str


@st.composite
def broken_blockset(draw: st.DrawFn) -> BrokenBlockSet:
    data = copy.deepcopy(draw(blockset_data()))
    key = draw(st.sampled_from(sorted(data)))
    entry = data[key]
    kind = draw(st.sampled_from(["dimension", "count", "shape"]))
    if kind == "dimension":
        field = draw(st.sampled_from(sorted(entry["dimensions"])))
        entry["dimensions"][field] = draw(
            WRONG_TYPES.filter(lambda v: v is not None) | OUT_OF_BOUNDS_DIMENSION
        )
        return BrokenBlockSet(data, key, f"dimensions.{field}")
    if kind == "count":
        entry["number_available"] = draw(
            st.sampled_from([-1, 1.5, "3", None, True, [], MAX_BLOCKS_PER_TYPE + 1, 10**300])
        )
        return BrokenBlockSet(data, key, "number_available")
    entry["shape"] = draw(st.sampled_from(["cone", "", 7, None]))
    return BrokenBlockSet(data, key, "shape")


# --- damaged files ----------------------------------------------------------------------------
def encoded(value: Any) -> st.SearchStrategy[bytes]:
    """`value` as file bytes: UTF-8 (sometimes with a BOM) or a wrong encoding."""
    text = json.dumps(value, ensure_ascii=False, allow_nan=True)
    return st.sampled_from(
        [
            text.encode("utf-8"),
            codecs.BOM_UTF8 + text.encode("utf-8"),
            codecs.BOM_UTF16_LE + text.encode("utf-16-le"),
            text.encode("utf-16-be"),
            text.encode("utf-32"),
            text.encode("latin-1", "replace") + b"\xff\xfe\xe9",
        ]
    )


damaged_json = st.one_of(
    st.binary(max_size=200),
    st.integers(min_value=20, max_value=60_000).map(lambda n: b"[" * n + b"]" * n),
    st.integers(min_value=20, max_value=60_000).map(lambda n: b'{"a":' * n + b"1" + b"}" * n),
    st.integers(min_value=400, max_value=6000).map(lambda n: b"[" + b"7" * n + b"]"),
    st.sampled_from([b"", b"null", b"[]", b"{}", b"NaN", b'"plan"', b"[1, 2", b"\x00\x1b[31m"]),
)


@st.composite
def plan_file(draw: st.DrawFn) -> bytes:
    """The bytes of a plan file: valid, wrongly encoded, broken in one field, or damaged."""
    choice = draw(st.sampled_from(["valid", "broken", "damaged"]))
    if choice == "damaged":
        return draw(damaged_json)
    data = draw(plan_data(max_blocks=3)) if choice == "valid" else draw(broken_plan()).data
    return draw(encoded(data))


@st.composite
def blockset_file(draw: st.DrawFn) -> bytes:
    choice = draw(st.sampled_from(["valid", "broken", "damaged"]))
    if choice == "damaged":
        return draw(damaged_json)
    data = draw(blockset_data()) if choice == "valid" else draw(broken_blockset()).data
    return draw(encoded(data))


# --- config files (TOML) ----------------------------------------------------------------------
TOML_VALUES = st.sampled_from(
    ["3", '"three"', "true", "[1, 2]", "{ a = 1 }", "1e400", "-1", '"gpt-4o"', '""', "2.5"]
)
TOML_KEYS = st.sampled_from(
    ["iterations", "agent", "model", "gif", "seed", "nope", "base-url", "blocks", "json-out"]
)
TOML_SECTIONS = st.sampled_from(["run", "check", "check", "execute", "bogus", "run.sub"])


@st.composite
def toml_file(draw: st.DrawFn) -> bytes:
    """A config file: tables of options, some unknown or of the wrong type, some bytes damaged."""
    lines = []
    for _ in range(draw(st.integers(min_value=0, max_value=3))):
        lines.append(f"[{draw(TOML_SECTIONS)}]")
        for _ in range(draw(st.integers(min_value=0, max_value=3))):
            lines.append(f"{draw(TOML_KEYS)} = {draw(TOML_VALUES)}")
    text = "\n".join(lines) + "\n"
    damage = draw(st.sampled_from(["none", "latin-1", "utf-16", "garbage", "control"]))
    if damage == "latin-1":
        return text.encode("utf-8") + b"# caf\xe9\n"
    if damage == "utf-16":
        return codecs.BOM_UTF16_LE + text.encode("utf-16-le")
    if damage == "garbage":
        return draw(st.binary(max_size=80))
    if damage == "control":
        return text.encode("utf-8") + b'model = "\x1b[31m\x00"\n'
    return text.encode("utf-8")


# --- Chat Completions replies -----------------------------------------------------------------
@st.composite
def completion_body(draw: st.DrawFn) -> bytes:
    """An HTTP 200 body from a model server: a real completion, or anything a proxy says."""
    choice = draw(st.sampled_from(["valid", "mutated", "other"]))
    if choice == "other":
        return draw(
            st.one_of(
                damaged_json,
                st.sampled_from([b"<html><body>502 Bad Gateway</body></html>", b"[]", b"{}"]),
                st.text(max_size=100).map(lambda t: t.encode("utf-8")),
            )
        )
    body: dict[str, Any] = {
        "id": "chatcmpl-x",
        "object": "chat.completion",
        "model": draw(st.text(max_size=10)),
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": draw(st.text(max_size=60))},
                "finish_reason": draw(st.sampled_from(["stop", "length", None])),
            }
        ],
        "usage": {"prompt_tokens": draw(small_int), "completion_tokens": draw(small_int)},
    }
    if choice == "mutated":
        target = draw(st.sampled_from(["choices", "message", "content", "usage", "tokens"]))
        junk = draw(WRONG_TYPES)
        if target == "choices":
            body["choices"] = junk
        elif target == "message":
            body["choices"][0]["message"] = junk
        elif target == "content":
            body["choices"][0]["message"]["content"] = junk
        elif target == "usage":
            body["usage"] = junk
        else:
            body["usage"]["prompt_tokens"] = junk
    return json.dumps(body).encode("utf-8")
