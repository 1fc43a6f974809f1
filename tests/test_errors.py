"""One family of domain errors: every input error is an IdfraError the CLI maps to exit 2."""

from __future__ import annotations

import pytest

from idfra import errors


@pytest.mark.parametrize(
    "error",
    [errors.BlockSetError, errors.PlanError, errors.ConfigError, errors.ParameterError],
)
def test_input_errors_are_input_errors(error: type[Exception]) -> None:
    assert issubclass(error, errors.InputError) and issubclass(error, errors.IdfraError)


@pytest.mark.parametrize("error", [errors.SimulationError, errors.LLMError, errors.LLMAnswerError])
def test_failures_that_are_not_bad_input_are_not_input_errors(error: type[Exception]) -> None:
    assert issubclass(error, errors.IdfraError) and not issubclass(error, errors.InputError)


def test_an_invalid_answer_is_an_llm_error() -> None:
    assert issubclass(errors.LLMAnswerError, errors.LLMError)
