"""Prices of model tokens: a table for common models, overridable by a dict or a JSON file."""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from idfra.config import LLM_PRICE_TABLE_ENV, LLM_PRICES
from idfra.errors import ConfigError

_DATE_SUFFIX = re.compile(r"-(\d{4}-\d{2}-\d{2}|\d{4})$")  # gpt-4o-2024-08-06, gpt-4-0613
TOKENS_PER_PRICE_UNIT = 1_000_000


class Price(BaseModel):
    """USD per 1M tokens."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    input: float = Field(ge=0)
    output: float = Field(ge=0)


PriceOverrides = Mapping[str, Price | Mapping[str, float] | tuple[float, float]]


class PriceTable:
    """Model name → `Price`; defaults ← `IDFRA_PRICE_TABLE` file ← explicit overrides.

    A name matches exactly, else without a provider prefix ("openai/gpt-4o"), else without a
    snapshot date ("gpt-4o-2024-08-06"). Anything else is unknown and costs 0.
    """

    def __init__(
        self, overrides: PriceOverrides | None = None, *, env: Mapping[str, str] | None = None
    ) -> None:
        env = os.environ if env is None else env
        self._prices: dict[str, Price] = {
            name: Price(input=i, output=o) for name, (i, o) in LLM_PRICES.items()
        }
        table_path = env.get(LLM_PRICE_TABLE_ENV, "").strip()
        if table_path:
            self._prices.update(load_price_file(Path(table_path)))
        for name, price in (overrides or {}).items():
            self._prices[name.lower()] = _as_price(price, where=f"price of {name!r}")

    def price_for(self, model: str) -> Price | None:
        """The price of `model`, or None when the table does not know it."""
        name = model.strip().lower()
        for candidate in (name, name.rsplit("/", 1)[-1]):
            if candidate in self._prices:
                return self._prices[candidate]
            undated = _DATE_SUFFIX.sub("", candidate)
            if undated in self._prices:
                return self._prices[undated]
        return None

    def cost(self, model: str, input_tokens: int, output_tokens: int) -> tuple[float, bool]:
        """(USD, whether the model's price is known) for one call's tokens."""
        price = self.price_for(model)
        if price is None:
            return 0.0, False
        usd = (input_tokens * price.input + output_tokens * price.output) / TOKENS_PER_PRICE_UNIT
        return usd, True


def load_price_file(path: Path) -> dict[str, Price]:
    """Read `{"model": {"input": usd_per_1M, "output": usd_per_1M}}` from a JSON file."""
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise ConfigError(f"{LLM_PRICE_TABLE_ENV}: cannot read {path}: {err.strerror}") from err
    except json.JSONDecodeError as err:
        raise ConfigError(f"{LLM_PRICE_TABLE_ENV}: {path} is not JSON: {err.msg}") from err
    if not isinstance(raw, dict):
        raise ConfigError(f"{LLM_PRICE_TABLE_ENV}: {path} must hold an object of model prices")
    return {
        str(name).lower(): _as_price(value, where=f"{path}: {name}") for name, value in raw.items()
    }


def _as_price(value: object, *, where: str) -> Price:
    if isinstance(value, Price):
        return value
    if isinstance(value, tuple | list) and len(value) == 2:
        value = {"input": value[0], "output": value[1]}
    try:
        return Price.model_validate(value)
    except ValidationError as err:
        problem = err.errors()[0]
        field = ".".join(str(p) for p in problem["loc"]) or "value"
        raise ConfigError(
            f"{where}: {field}: {problem['msg']} (expected {{'input': usd, 'output': usd}})"
        ) from err
