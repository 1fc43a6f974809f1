"""Decoding a user's JSON file: any bytes give a value or one error naming the file."""

from __future__ import annotations

import codecs

import pytest

from idfra.errors import InputError, PlanError
from idfra.jsonfile import (
    MAX_JSON_DEPTH,
    MAX_NUMBER_DIGITS,
    parse_toml_text,
    read_json_file,
    read_toml_file,
)


def _file(tmp_path, data: bytes):
    path = tmp_path / "f.json"
    path.write_bytes(data)
    return path


def test_utf8_with_or_without_bom_is_read(tmp_path):
    assert read_json_file(_file(tmp_path, '{"a": "größer"}'.encode())) == {"a": "größer"}
    assert read_json_file(_file(tmp_path, codecs.BOM_UTF8 + b"[1]")) == [1]


def test_nesting_up_to_the_limit_is_read_and_beyond_it_refused(tmp_path):
    depth = MAX_JSON_DEPTH
    assert read_json_file(_file(tmp_path, b"[" * depth + b"]" * depth)) is not None
    with pytest.raises(InputError, match=f"nested deeper than {depth} levels"):
        read_json_file(_file(tmp_path, b"[" * (depth + 1) + b"]" * (depth + 1)))


def test_numbers_up_to_the_digit_limit_are_read(tmp_path):
    digits = MAX_NUMBER_DIGITS
    assert read_json_file(_file(tmp_path, b"9" * digits)) == int("9" * digits)
    with pytest.raises(InputError, match=f"{digits + 1} digits is too long"):
        read_json_file(_file(tmp_path, b"9" * (digits + 1)))
    with pytest.raises(InputError, match="characters is too long"):
        read_json_file(_file(tmp_path, b"0." + b"5" * digits))


def test_the_error_class_is_the_callers(tmp_path):
    with pytest.raises(PlanError, match="not valid JSON"):
        read_json_file(_file(tmp_path, b"{"), error=PlanError)
    with pytest.raises(PlanError, match="cannot read"):
        read_json_file(tmp_path / "missing.json", error=PlanError)


def test_toml_numbers_up_to_the_digit_limit_are_read_and_longer_ones_refused():
    digits = MAX_NUMBER_DIGITS
    assert parse_toml_text("a = " + "9" * digits, source="c.toml") == {"a": int("9" * digits)}
    with pytest.raises(
        InputError, match=f"^c.toml: a number with {digits + 1} digits is too long$"
    ):
        parse_toml_text("a = " + "9" * (digits + 1), source="c.toml")


def test_toml_nesting_python_cannot_follow_is_one_error(tmp_path):
    path = tmp_path / "c.toml"
    path.write_bytes(b"a = " + b"[" * 3000 + b"]" * 3000)
    with pytest.raises(PlanError, match=r"c\.toml: not valid TOML \(nested too deeply\)$"):
        read_toml_file(path, error=PlanError)
    path.write_text("a = [[[1]]]\n")
    assert read_toml_file(path) == {"a": [[[1]]]}


def test_a_nul_byte_is_refused_as_utf16_without_a_bom(tmp_path):
    with pytest.raises(InputError, match="a NUL byte at offset 1, so not UTF-8 text"):
        read_json_file(_file(tmp_path, "[1]".encode("utf-16-le")))
