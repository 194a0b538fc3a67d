# Copyright 2026 boom_planner maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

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
