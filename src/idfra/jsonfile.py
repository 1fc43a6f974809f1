"""Reading a JSON or TOML file that a user hands us: any bytes give a value or one clear error.

Text is UTF-8 (an optional UTF-8 BOM is dropped); a UTF-16 or UTF-32 BOM, a NUL byte (as
UTF-16 without a BOM has), other bytes that are not UTF-8, nesting deeper than
`MAX_JSON_DEPTH` and numbers longer than `MAX_NUMBER_DIGITS` are refused with a message
naming the file and the problem. TOML is held to the same limits: its nesting (which
`tomllib` follows by recursion) and its integer literals (which Python refuses beyond 4,300
digits with a ValueError) end in the same error.
"""

from __future__ import annotations

import codecs
import json
import re
import tomllib
from pathlib import Path
from typing import Any

from idfra.errors import InputError

MAX_JSON_DEPTH = 200  # far beyond any plan or block set; keeps decoding off the recursion limit
MAX_NUMBER_DIGITS = 400  # longer literals are refused before Python's own digit limit trips
_WIDE_BOMS = (
    (codecs.BOM_UTF32_LE, "UTF-32"),
    (codecs.BOM_UTF32_BE, "UTF-32"),
    (codecs.BOM_UTF16_LE, "UTF-16"),
    (codecs.BOM_UTF16_BE, "UTF-16"),
)


def decode_text(data: bytes, *, source: str, error: type[InputError] = InputError) -> str:
    """`data` as UTF-8 text, or `error` saying why it is not."""
    for bom, name in _WIDE_BOMS:
        if data.startswith(bom):
            raise error(f"{source}: the file is {name} text; save it as UTF-8")
    nul = data.find(b"\x00")
    if nul >= 0:  # neither JSON nor TOML text may hold one; UTF-16 without a BOM is full of them
        raise error(
            f"{source}: a NUL byte at offset {nul}, so not UTF-8 text (UTF-16 without a BOM?)"
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(
            f"{source}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})"
        ) from None


def parse_json_text(text: str, *, source: str, error: type[InputError] = InputError) -> Any:
    """The JSON value in `text`, or `error` naming the line and the problem."""
    depth = _max_depth(text)
    if depth > MAX_JSON_DEPTH:
        raise error(f"{source}: JSON nested deeper than {MAX_JSON_DEPTH} levels")
    try:
        return json.loads(text, parse_int=_bounded_int, parse_float=_bounded_float)
    except json.JSONDecodeError as exc:
        raise error(f"{source}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except _NumberTooLong as exc:
        raise error(f"{source}: {exc}") from None
    except RecursionError:  # nesting the depth count could not see (it cannot happen, but)
        raise error(f"{source}: JSON nested too deeply") from None


def read_json_file(path: Path, *, error: type[InputError] = InputError) -> Any:
    """Read and decode `path`; every failure is `error` with one line naming the file."""
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise error(f"{source}: cannot read ({exc.strerror or exc})") from None
    text = decode_text(data, source=source, error=error)
    return parse_json_text(text, source=source, error=error)


def parse_toml_text(
    text: str, *, source: str, error: type[InputError] = InputError
) -> dict[str, Any]:
    """The TOML document in `text`, or `error` naming the problem (one line)."""
    longest = max((len(m.group()) for m in _DIGIT_RUN.finditer(text)), default=0)
    if longest > MAX_NUMBER_DIGITS:
        raise error(f"{source}: a number with {longest} digits is too long")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{source}: not valid TOML ({_one_line(str(exc))})") from None
    except RecursionError:
        raise error(f"{source}: not valid TOML (nested too deeply)") from None
    except ValueError as exc:  # a literal Python will not convert (the digit scan cannot miss one)
        raise error(f"{source}: not valid TOML ({_one_line(str(exc))})") from None


def read_toml_file(path: Path, *, error: type[InputError] = InputError) -> dict[str, Any]:
    """Read and decode the TOML file `path`; every failure is `error` naming the file."""
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise error(f"{source}: cannot read ({exc.strerror or exc})") from None
    return parse_toml_text(
        decode_text(data, source=source, error=error), source=source, error=error
    )


# digits with TOML's underscores between them (``1_000``); a run inside a string counts too,
# which only refuses strings no spec or config file has
_DIGIT_RUN = re.compile(r"[0-9][0-9_]*")


def _one_line(text: str) -> str:
    return " ".join(text.split())


class _NumberTooLong(ValueError):
    pass


def _bounded_int(literal: str) -> int:
    if len(literal) > MAX_NUMBER_DIGITS:
        raise _NumberTooLong(f"a number with {len(literal)} digits is too long")
    return int(literal)


def _bounded_float(literal: str) -> float:
    if len(literal) > MAX_NUMBER_DIGITS:
        raise _NumberTooLong(f"a number with {len(literal)} characters is too long")
    return float(literal)


def _max_depth(text: str) -> int:
    """The deepest bracket nesting outside strings (an upper bound on the JSON's depth)."""
    depth = deepest = 0
    in_string = escaped = False
    for char in text:
        if in_string:
            if escaped:
                escaped = False
            elif char == "\\":
                escaped = True
            elif char == '"':
                in_string = False
        elif char == '"':
            in_string = True
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth -= 1
    return deepest
