"""Decoding a user's JSON file: any bytes give a value or one error naming the file."""

from __future__ import annotations

import codecs

import pytest

from idfra.errors import InputError, PlanError
from idfra.jsonfile import MAX_JSON_DEPTH, MAX_NUMBER_DIGITS, read_json_file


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
