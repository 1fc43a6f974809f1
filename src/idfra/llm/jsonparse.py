"""Tolerant JSON extraction from model answers.

Models wrap JSON in ```json fences, embed it in prose, leave trailing commas and comments, or
answer Python literals. `json_candidates` finds every plausible value, best first; the caller
validates them against its schema. Truncated JSON is reported, never guessed at.
"""

from __future__ import annotations

import ast
import json
import re
from typing import Any

MAX_ANSWER_CHARS = 500_000  # longer answers are not scanned (quadratic worst case)
MAX_SPAN_TRIES = 200  # bracket positions tried per answer

_FENCE = re.compile(r"```[ \t]*([A-Za-z0-9_+-]*)[^\n]*\n(.*?)```", re.DOTALL)
_THINK = re.compile(r"^\s*<think>.*?</think>", re.DOTALL | re.IGNORECASE)  # reasoning preamble
_PY_NAMES = {"true": True, "false": False, "null": None, "True": True, "False": False}
_PY_NAMES["None"] = None
_CLOSERS = {"{": "}", "[": "]"}


class JSONExtractError(ValueError):
    """No JSON value could be read from an answer; the message says why, for a re-ask."""


def extract_json(text: str) -> Any:
    """The first JSON value found in `text` (see `json_candidates`)."""
    return json_candidates(text)[0]


def json_candidates(text: str) -> list[Any]:
    """Every JSON value `text` plausibly holds, in order of preference.

    Order: fenced code blocks, the whole answer, then balanced {...} / [...] spans in prose
    (a span that parses is not searched for nested values).

    Raises:
        JSONExtractError: nothing parses; the message names the most telling problem.
    """
    if len(text) > MAX_ANSWER_CHARS:
        raise JSONExtractError(f"the answer is too long to parse ({len(text)} characters)")
    text = _THINK.sub("", text)
    values: list[Any] = []
    parsed: dict[str, bool] = {}
    errors: list[str] = []

    def consider(chunk: str) -> bool:
        chunk = chunk.strip()
        if chunk not in parsed:
            try:
                values.append(loads_tolerant(chunk))
                parsed[chunk] = True
            except JSONExtractError as err:
                parsed[chunk] = False
                errors.append(str(err))
        return parsed[chunk]

    for match in _FENCE.finditer(text):
        consider(match.group(2))
    if text.strip().startswith(("{", "[")):
        consider(text)
    truncated: str | None = None
    start = 0
    for _ in range(MAX_SPAN_TRIES):
        begin = _next_opener(text, start)
        if begin is None:
            break
        end = _matching_close(text, begin)
        if end is None:
            if truncated is None:
                line = text.count("\n", 0, begin) + 1
                kind = "object" if text[begin] == "{" else "array"
                truncated = (
                    f"the JSON {kind} starting at line {line} is never closed "
                    "(the answer looks truncated)"
                )
            start = begin + 1
        else:
            start = end + 1 if consider(text[begin : end + 1]) else begin + 1
    if values:
        return values
    if truncated is not None:
        errors.insert(0, truncated)
    if not errors:
        raise JSONExtractError("the answer contains no JSON object or array")
    raise JSONExtractError(errors[0])


def loads_tolerant(chunk: str) -> Any:
    """Parse one JSON value, forgiving comments, trailing commas and Python literals.

    Raises:
        JSONExtractError: the chunk is not (repairable) JSON; carries the JSON decoder's message.
    """
    try:
        return json.loads(chunk)
    except json.JSONDecodeError as err:
        strict_error = f"invalid JSON: {err.msg} at line {err.lineno} column {err.colno}"
    repaired = strip_trailing_commas(strip_comments(chunk))
    try:
        return json.loads(repaired)
    except json.JSONDecodeError:
        pass
    value = _python_literal(repaired)
    if value is not _MISSING:
        return value
    raise JSONExtractError(strict_error)


def strip_comments(text: str) -> str:
    """Remove // line, /* block */ and # line comments outside of strings."""
    out: list[str] = []
    i, n = 0, len(text)
    quote: str | None = None
    while i < n:
        c = text[i]
        if quote:
            out.append(c)
            if c == "\\" and i + 1 < n:
                out.append(text[i + 1])
                i += 2
                continue
            if c == quote:
                quote = None
            i += 1
        elif c in "\"'":
            quote = c
            out.append(c)
            i += 1
        elif text.startswith("//", i) or c == "#":
            end = text.find("\n", i)
            i = n if end < 0 else end
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            i = n if end < 0 else end + 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


def strip_trailing_commas(text: str) -> str:
    """Remove commas directly before a closing } or ] outside of strings."""
    out: list[str] = []
    quote: str | None = None
    escaped = False
    for c in text:
        if quote:
            out.append(c)
            if escaped:
                escaped = False
            elif c == "\\":
                escaped = True
            elif c == quote:
                quote = None
            continue
        if c in "\"'":
            quote = c
        elif c in "}]":
            j = len(out) - 1
            while j >= 0 and out[j].isspace():
                j -= 1
            if j >= 0 and out[j] == ",":
                del out[j]
        out.append(c)
    return "".join(out)


_MISSING = object()


def _python_literal(chunk: str) -> Any:
    """A dict/list written as a Python literal (single quotes, True/None), else _MISSING."""
    if not chunk.lstrip().startswith(("{", "[")):
        return _MISSING
    try:
        tree = ast.parse(chunk.strip(), mode="eval")
        return _literal(tree.body)
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return _MISSING


def _literal(node: ast.AST) -> Any:
    if isinstance(node, ast.Constant) and isinstance(node.value, str | int | float | bool):
        return node.value
    if isinstance(node, ast.Constant) and node.value is None:
        return None
    if isinstance(node, ast.Name) and node.id in _PY_NAMES:
        return _PY_NAMES[node.id]
    if isinstance(node, ast.List | ast.Tuple):
        return [_literal(item) for item in node.elts]
    if isinstance(node, ast.Dict):
        keys = [key for key in node.keys if key is not None]
        if len(keys) != len(node.keys):
            raise ValueError("dict unpacking is not a literal")
        return {str(_literal(k)): _literal(v) for k, v in zip(keys, node.values, strict=True)}
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        operand = _literal(node.operand)
        if isinstance(operand, int | float) and not isinstance(operand, bool):
            return -operand if isinstance(node.op, ast.USub) else operand
    raise ValueError(f"not a literal: {type(node).__name__}")


def _next_opener(text: str, start: int) -> int | None:
    positions = [p for p in (text.find("{", start), text.find("[", start)) if p >= 0]
    return min(positions) if positions else None


def _matching_close(text: str, begin: int) -> int | None:
    """Index of the bracket closing the one at `begin` (string-aware); None if it never closes."""
    stack: list[str] = []
    quote: str | None = None
    escaped = False
    for i in range(begin, len(text)):
        c = text[i]
        if quote:
            if escaped:
                escaped = False
            elif c == "\\":
                escaped = True
            elif c == quote or (c == "\n" and quote == "'"):
                quote = None  # an apostrophe in prose does not open a string across lines
            continue
        if c in "\"'":
            quote = c
        elif c in _CLOSERS:
            stack.append(_CLOSERS[c])
        elif c in "}]":
            if not stack or stack.pop() != c:
                return None
            if not stack:
                return i
    return None
