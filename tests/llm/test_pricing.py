"""The price table: defaults, name matching and overrides."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from idfra.errors import ConfigError
from idfra.llm import Price, PriceTable


@pytest.mark.parametrize(
    ("model", "price"),
    [
        ("gpt-4o", Price(input=2.50, output=10.00)),
        ("gpt-4o-2024-08-06", Price(input=2.50, output=10.00)),
        ("openai/gpt-4o", Price(input=2.50, output=10.00)),
        ("gpt-4o-2024-05-13", Price(input=5.00, output=15.00)),
        ("gpt-4o-mini", Price(input=0.15, output=0.60)),
        ("gpt-4o-mini-2024-07-18", Price(input=0.15, output=0.60)),
        ("gpt-4.1-mini", Price(input=0.40, output=1.60)),
        ("o4-mini", Price(input=1.10, output=4.40)),
    ],
)
def test_common_models_have_list_prices(model: str, price: Price):
    assert PriceTable(env={}).price_for(model) == price


def test_a_model_is_not_priced_by_a_mere_prefix():
    assert PriceTable(env={}).price_for("gpt-4o-audio-preview") is None


def test_cost_is_per_million_tokens_and_unknown_models_cost_nothing():
    table = PriceTable(env={})
    assert table.cost("gpt-4o", 1_000_000, 100_000) == (pytest.approx(3.5), True)
    assert table.cost("qwen2.5-vl:7b", 1_000_000, 100_000) == (0.0, False)


def test_overrides_replace_defaults_and_add_models():
    table = PriceTable({"gpt-4o": {"input": 1.0, "output": 2.0}, "Local": (0.0, 0.0)}, env={})
    assert table.price_for("gpt-4o") == Price(input=1.0, output=2.0)
    assert table.cost("local", 10, 10) == (0.0, True)


def test_a_price_file_named_by_the_environment_is_read(tmp_path: Path):
    path = tmp_path / "prices.json"
    path.write_text(json.dumps({"llava": {"input": 0.5, "output": 0.5}}))
    table = PriceTable(env={"IDFRA_PRICE_TABLE": str(path)})
    assert table.price_for("llava") == Price(input=0.5, output=0.5)
    assert table.price_for("gpt-4o") is not None


@pytest.mark.parametrize(
    ("content", "problem"),
    [
        ("{not json", "is not JSON"),
        ('["gpt-4o"]', "must hold an object"),
        ('{"m": {"input": -1, "output": 1}}', "input"),
        ('{"m": {"in": 1}}', "expected"),
    ],
)
def test_a_bad_price_file_is_a_configuration_error_naming_it(
    tmp_path: Path, content: str, problem: str
):
    path = tmp_path / "prices.json"
    path.write_text(content)
    with pytest.raises(ConfigError, match=problem) as caught:
        PriceTable(env={"IDFRA_PRICE_TABLE": str(path)})
    assert "IDFRA_PRICE_TABLE" in str(caught.value) or str(path) in str(caught.value)


def test_a_missing_price_file_is_a_configuration_error(tmp_path: Path):
    with pytest.raises(ConfigError, match="cannot read"):
        PriceTable(env={"IDFRA_PRICE_TABLE": str(tmp_path / "nope.json")})
