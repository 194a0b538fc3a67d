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

"""Jog commands: the two frames a TwistStamped on ``/boom/jog`` may use, checked.

``boom_base`` (REP 103: x forward at slew 0, z up)
    ``linear`` is the outlet's velocity (m/s) in ``boom_base``.  ``angular`` must be zero: the
    outlet is a point, it has no orientation to turn.
``boom_cylindrical``
    The two sticks of a boom remote, about the slewing axis: ``linear.x`` radial (m/s, + out
    from the axis), ``linear.z`` vertical (m/s, + up), ``angular.z`` slew rate (rad/s, + turns
    the boom counter-clockwise seen from above, REP 103).  ``linear.y``, ``angular.x`` and
    ``angular.y`` must be zero.

Values are speeds (MoveIt Servo's ``command_in_type: speed_units``); a remote scales its stick
deflection to them.  Anything else (another frame, NaN, a component the frame does not use) is
a ``ValueError`` whose message says why, which a node turns into a refusal; such a command
never moves the boom.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

#: The outlet's velocity in the base frame (the planner's ``frame_id``).
BASE_FRAME = "boom_base"
#: Radial / vertical / slew rates about the slewing axis.
CYLINDRICAL_FRAME = "boom_cylindrical"
_AXES = ("x", "y", "z")
#: m: the tangential speed of an outlet nearer the slewing axis is taken at this radius.
MIN_RADIUS = 0.1


@dataclass(frozen=True)
class JogCommand:
    """A checked jog command: its frame, ``linear`` (3,) and ``angular`` (3,), and its stamp
    (s, on the clock the controller is given with ``now``; None: never stale by age)."""

    frame: str
    linear: np.ndarray
    angular: np.ndarray
    stamp: float | None = None

    @property
    def is_zero(self) -> bool:
        return not (self.linear.any() or self.angular.any())


def jog_command(frame_id: str, linear: Sequence[float], angular: Sequence[float] = (0, 0, 0),
                stamp: float | None = None, base_frame: str = BASE_FRAME) -> JogCommand:
    """Check a twist and return it as a :class:`JogCommand` (``ValueError`` with the reason).

    ``base_frame`` is the name the planner gives ``boom_base`` (its ``frame_id`` parameter).
    """
    frames = (base_frame, CYLINDRICAL_FRAME)
    if frame_id not in frames:
        given = f"frame {frame_id!r}" if frame_id else "no frame_id"
        raise ValueError(f"jog refused: {given}; use {base_frame} (outlet velocity) or "
                         f"{CYLINDRICAL_FRAME} (radial linear.x, vertical linear.z, slew "
                         f"angular.z)")
    vectors = {}
    for name, value in (("linear", linear), ("angular", angular)):
        try:
            vector = np.array(value, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"jog refused: {name} is not three numbers: {value!r}") from None
        if vector.shape != (3,):
            raise ValueError(f"jog refused: {name} needs 3 values, got {vector.size}")
        for axis, v in zip(_AXES, vector):
            if not math.isfinite(v):
                raise ValueError(f"jog refused: {name}.{axis} is {v}")
        vectors[name] = vector
    if stamp is not None and not math.isfinite(stamp):
        raise ValueError(f"jog refused: stamp is {stamp}")
    lin, ang = vectors["linear"], vectors["angular"]
    if frame_id == base_frame:
        if ang.any():
            raise ValueError(f"jog refused: angular velocity in {base_frame} (the outlet is a "
                             f"point); slew with angular.z in {CYLINDRICAL_FRAME}")
        frame = BASE_FRAME
    else:
        unused = [f"{n}.{a}" for n, v in (("linear", lin), ("angular", ang))
                  for a, x in zip(_AXES, v) if x != 0.0 and f"{n}.{a}" not in
                  ("linear.x", "linear.z", "angular.z")]
        if unused:
            raise ValueError(f"jog refused: {', '.join(unused)} not used in {CYLINDRICAL_FRAME} "
                             f"(linear.x radial, linear.z vertical, angular.z slew)")
        frame = CYLINDRICAL_FRAME
    return JogCommand(frame, lin, ang, stamp)


def cylindrical_rates(command: JogCommand, slew: float, radius: float) -> np.ndarray:
    """``(radial m/s, vertical m/s, slew rad/s)`` the command asks for with the outlet at
    ``radius`` (m) from the slewing axis and the boom at ``slew`` (rad).

    In ``boom_base`` the outlet velocity splits into its radial part, its vertical part and its
    tangential part, which the slew gives at ``radius`` (the outlet on the axis, radius 0, is a
    singularity: a tangential speed there needs an unbounded slew rate; within
    :data:`MIN_RADIUS` it is taken at that radius, and the slew's speed limit then scales the
    whole motion down).
    """
    if command.frame == CYLINDRICAL_FRAME:
        return np.array([command.linear[0], command.linear[2], command.angular[2]])
    c, s = math.cos(slew), math.sin(slew)
    v = command.linear
    tangential = -s * v[0] + c * v[1]
    return np.array([c * v[0] + s * v[1], v[2], tangential / max(radius, MIN_RADIUS)])


def outlet_speed(rates: np.ndarray, radius: float) -> float:
    """Outlet speed (m/s) of cylindrical ``rates`` with the outlet at ``radius``."""
    return math.sqrt(rates[0] ** 2 + rates[1] ** 2 + (rates[2] * radius) ** 2)
