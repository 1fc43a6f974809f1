"""One family of domain errors; only the CLI turns them into exit codes."""

from __future__ import annotations

import reprlib


class IdfraError(Exception):
    """Base of every error idfra raises on purpose."""


class InputError(IdfraError):
    """Bad input or configuration: a file, a field or an option is wrong (exit code 2).

    The message names what was wrong and where, in one line.
    """


class BlockSetError(InputError):
    """A block set file is malformed."""


class PlanError(InputError):
    """A plan file is malformed."""


class ConfigError(InputError):
    """The configuration (API key, base URL, options) cannot work."""


class ParameterError(InputError):
    """A parameter object (physics, motion, spawn, run settings) holds a value it cannot mean."""


class SimulationError(IdfraError):
    """The simulator could not do what was asked (not a failed build: that is a result)."""


class LLMError(IdfraError):
    """A model call failed after its bounded retries."""


class LLMAnswerError(LLMError):
    """The model's answer could not be parsed or validated after the allowed re-asks."""


def _short_repr() -> reprlib.Repr:
    short = reprlib.Repr()
    short.maxlevel, short.maxstring, short.maxother = 2, 60, 60
    short.maxlist = short.maxdict = short.maxtuple = 4
    short.maxlong = 40
    return short


_REPR = _short_repr()


def shown(value: object) -> str:
    """A value as an error message quotes it: one short line, however big or deep it is."""
    return _REPR.repr(value)
