"""The parameter schema's building blocks, shared by :mod:`config` and :mod:`hydraulics`.

Kept apart so that the hydraulics model can declare its ``hydraulics.*`` group next to the code
that reads it without importing :mod:`config` (which builds the model): no import cycle.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


class ConfigError(ValueError):
    """A configuration value is missing or invalid; ``key`` names the parameter."""

    def __init__(self, key: str, reason: str) -> None:
        super().__init__(f"{key}: {reason}")
        self.key = key
        self.reason = reason


@dataclass(frozen=True)
class Parameter:
    """Schema entry of one parameter.

    ``kind`` is one of ``float``, ``int``, ``str``, ``float[]``, ``str[]``.  ``low``/``high`` bound
    every element (inclusive); ``choices`` restricts strings; ``length`` is ``'joints'``,
    ``'arms'`` or a fixed integer for arrays.
    """

    name: str
    kind: str
    description: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    length: str | int | None = None
    required: bool = True
    default: Any = None
