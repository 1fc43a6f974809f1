"""The package states its API: every name in ``__all__`` resolves, and importing is cheap."""

from __future__ import annotations

import subprocess
import sys

import pytest

import idfra

PROMISED = ("load_plan", "parse_plan", "load_blockset", "allocate", "check_plan", "execute_plan")


def test_the_promised_functions_are_exported() -> None:
    assert set(PROMISED) <= set(idfra.__all__)
    for name in PROMISED:
        assert callable(getattr(idfra, name)), name
        assert name in (idfra.__doc__ or ""), f"the docstring does not mention {name}"


@pytest.mark.parametrize("name", [n for n in idfra.__all__ if n != "__version__"])
def test_every_exported_name_resolves_to_what_its_module_defines(name: str) -> None:
    value = getattr(idfra, name)
    assert value.__module__.startswith("idfra.")


def test_all_lists_exactly_the_lazy_exports() -> None:
    assert sorted(idfra.__all__) == sorted(["__version__", *idfra._EXPORTS])


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'load_everything'"):
        _ = idfra.load_everything  # type: ignore[attr-defined]


def test_importing_idfra_loads_no_simulator_or_model_client() -> None:
    heavy = ("pybullet", "openai", "matplotlib", "numpy")
    code = f"import sys, idfra; print(sorted(m for m in {heavy!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
