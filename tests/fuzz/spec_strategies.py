"""Hypothesis strategies for experiment specs (TOML): valid ones, one key made wrong, damaged files.

A spec comes with the files it names (a block set beside it, a ``manual:`` verdicts file), so
a valid spec is valid from its own folder only; a wrong key is known, so a property can check
that the error names it.
"""

from __future__ import annotations

import codecs
import json
from dataclasses import dataclass, field
from typing import Any

from hypothesis import strategies as st

from idfra.config import SPEC_SEED_LIMIT

SET_FILE = "sets/small.json"  # written beside the spec when a target names it
VERDICTS_FILE = "verdicts.csv"
SMALL_SET = {
    "cube": {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 25}, "number_available": 4}
}
VERDICTS = "target,run,i,j,winner\ntower,0,0,1,equal\n"
# a few paper targets and bundled sets (the paper's fifteen take long to resolve)
TARGET_NAMES = ("Giraffe", "house", "Taj Mahal", "sheep")
TABLE_TARGETS = (("tower", SET_FILE), ("Zebra", "giraffe"), ("Boat", "ship"))
# what a TOML basic string holds raw (no control characters, no lone surrogates)
TEXT = st.characters(codec="utf-8", exclude_categories=["Cc", "Cs"])
WRONG_VALUES = st.sampled_from(
    [-1, 0, SPEC_SEED_LIMIT, 2**70, 1.5, True, "", "x", [], [0], {}, {"a": 1},
     "file:///etc/passwd", "manual:", "manual:missing.csv"]
)  # fmt: skip


def toml_value(value: Any) -> str:
    """`value` as a TOML literal (strings as JSON's, which TOML's basic strings read alike)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + "}"


def toml_document(data: dict[str, Any]) -> str:
    """Top-level keys first, then one table per section."""
    lines = [f"{k} = {toml_value(v)}" for k, v in data.items() if not _is_section(k, v)]
    for key, value in data.items():
        if _is_section(key, value):
            lines.append(f"[{key}]")
            lines.extend(f"{k} = {toml_value(v)}" for k, v in value.items())
    return "\n".join(lines) + "\n"


SECTIONS = ("idfra", "bloxnet", "recognition", "feasibility", "iterations")


def _is_section(key: str, value: Any) -> bool:
    return key in SECTIONS and isinstance(value, dict)


@dataclass
class SpecCase:
    """A spec as data, the files beside it, and the key made wrong (None: all valid)."""

    data: dict[str, Any]
    files: dict[str, str] = field(default_factory=dict)
    key: str | None = None


@st.composite
def valid_spec(draw: st.DrawFn) -> SpecCase:
    files: dict[str, str] = {}
    chosen = draw(
        st.lists(st.sampled_from(TARGET_NAMES + TABLE_TARGETS), min_size=1, max_size=3, unique=True)
    )
    targets: list[Any] = []
    for item in chosen:
        if isinstance(item, tuple):
            targets.append({"target": item[0], "blocks": item[1]})
            if item[1] == SET_FILE:
                files[SET_FILE] = json.dumps(SMALL_SET)
        else:
            targets.append(item)
    names = [t["target"] if isinstance(t, dict) else t for t in targets]
    data: dict[str, Any] = {
        "name": draw(st.text(TEXT, max_size=20)),
        "targets": targets,
        "methods": draw(
            st.lists(st.sampled_from(["idfra", "bloxnet"]), min_size=1, max_size=2, unique=True)
        ),
        "runs": draw(st.integers(min_value=1, max_value=100)),
        "seed": draw(st.integers(min_value=0, max_value=SPEC_SEED_LIMIT - 1)),
        "agent": draw(st.sampled_from(["llm", "offline"])),
        "model": draw(st.sampled_from(["gpt-4o", "gpt-4o-mini", "local"])),
        "max_concurrent_requests": draw(st.integers(min_value=1, max_value=256)),
        "idfra": {
            "iterations": draw(st.integers(min_value=1, max_value=100)),
            "gif": draw(st.booleans()),
        },
        "bloxnet": {
            "candidates": draw(st.integers(min_value=1, max_value=20)),
            "corrections": draw(st.integers(min_value=0, max_value=5)),
        },
        "recognition": {
            "n": draw(st.lists(st.integers(min_value=2, max_value=10), min_size=1, unique=True)),
            "trials": draw(st.integers(min_value=1, max_value=100)),
        },
        "feasibility": {
            "targets": draw(st.lists(st.sampled_from(names), unique=True)),
            "trials": draw(st.integers(min_value=1, max_value=1000)),
        },
        "iterations": {"judge": draw(st.sampled_from(["rules", "vlm", f"manual:{VERDICTS_FILE}"]))},
    }
    if draw(st.booleans()):
        data["base_url"] = draw(
            st.sampled_from(["http://127.0.0.1:8000/v1", "https://h.example/v1"])
        )
    if data["iterations"]["judge"].startswith("manual:"):
        files[VERDICTS_FILE] = VERDICTS
    return SpecCase(data, files)


@st.composite
def broken_spec(draw: st.DrawFn) -> SpecCase:
    """A valid spec with one key's value replaced by a wrong one (which may happen to be valid)."""
    case = draw(valid_spec())
    keys = [k for k, v in case.data.items() if not _is_section(k, v)]
    keys += [f"{s}.{k}" for s in SECTIONS for k in case.data[s]]
    key = draw(st.sampled_from(sorted(keys)))
    section, _, inner = key.rpartition(".")
    (case.data[section] if section else case.data)[inner] = draw(WRONG_VALUES)
    case.key = key
    return case


@st.composite
def spec_file(draw: st.DrawFn) -> tuple[bytes, dict[str, str]]:
    """The bytes of a spec file and the files beside it: valid, one key wrong, or damaged."""
    case = draw(st.one_of(valid_spec(), broken_spec()))
    text = toml_document(case.data)
    damage = draw(st.sampled_from(["none", "none", "latin-1", "utf-16", "deep", "digits", "cut"]))
    if damage == "latin-1":
        return text.encode("utf-8") + b"# caf\xe9\n", case.files
    if damage == "utf-16":
        return codecs.BOM_UTF16_LE + text.encode("utf-16-le"), case.files
    if damage == "deep":
        depth = draw(st.integers(min_value=500, max_value=6000))
        return text.encode() + b"x = " + b"[" * depth + b"]" * depth + b"\n", case.files
    if damage == "digits":
        digits = draw(st.integers(min_value=401, max_value=6000))
        return b"seed = " + b"9" * digits + b"\n" + text.encode(), case.files
    if damage == "cut":
        cut = draw(st.integers(min_value=0, max_value=len(text)))
        return text[:cut].encode("utf-8"), case.files
    return text.encode("utf-8"), case.files
