"""Parameter objects refuse values they cannot mean, at construction."""

from __future__ import annotations

from typing import Any

import pytest

from idfra.config import (
    MOTION,
    PHYSICS,
    RECORDING,
    SPAWN,
    TEMPERATURES,
    MotionParams,
    PhysicsParams,
    RecordingParams,
    SpawnParams,
    Temperatures,
)
from idfra.errors import InputError, ParameterError


def test_the_defaults_are_valid() -> None:
    assert PhysicsParams() == PHYSICS and MotionParams() == MOTION and SpawnParams() == SPAWN
    assert RecordingParams() == RECORDING and Temperatures() == TEMPERATURES


@pytest.mark.parametrize(
    ("factory", "field", "value", "expected"),
    [
        (PhysicsParams, "dt", 0.0, "PhysicsParams.dt: expected > 0, got 0.0"),
        (PhysicsParams, "dt", -0.001, "expected > 0"),
        (PhysicsParams, "settle_seconds", float("inf"), "expected a finite number"),
        (PhysicsParams, "lateral_friction", float("nan"), "expected a finite number"),
        (PhysicsParams, "density_kg_m3", True, "expected a number, got True"),
        (PhysicsParams, "density_kg_m3", "1000", "expected a number, got '1000'"),
        (MotionParams, "max_pick_attempts", 1.5, "MotionParams.max_pick_attempts: expected an int"),
        (MotionParams, "transit_speed_m_s", 0, "expected > 0"),
        (SpawnParams, "max_attempts", 0, "SpawnParams.max_attempts: expected > 0"),
        (RecordingParams, "gif_fps", -8, "expected > 0"),
        (Temperatures, "judge", -0.1, "Temperatures.judge: expected >= 0"),
    ],
)
def test_a_bad_value_names_the_class_the_field_and_what_was_expected(
    factory: Any, field: str, value: Any, expected: str
) -> None:
    with pytest.raises(ParameterError, match=expected.replace(".", r"\.")):
        factory(**{field: value})


def test_signed_and_zero_allowed_fields() -> None:
    assert PhysicsParams(gravity=-1.62).gravity == -1.62
    assert PhysicsParams(gravity=0.0).gravity == 0.0
    assert Temperatures(selector=0.0).selector == 0.0


def test_parameter_errors_are_input_errors() -> None:
    assert issubclass(ParameterError, InputError)
