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

"""Obstacle scenes: the YAML format, its validation and power-line clearance rules.

A scene file holds a list under ``obstacles:``; each entry has a ``name`` and a ``type``:

``box``        ``size`` [x, y, z] (m), ``position`` (centre), ``rpy`` (rad, ROS convention)
``sphere``     ``radius``, ``position``
``cylinder``   ``radius``, ``length``, ``position``, ``rpy``; the axis is the local z
``power_line`` ``start``, ``end`` (m), optional ``voltage_kv``: a conductor of 0.02 m radius
``ground``     ``z``: everything below this height is solid (pits and basements are reached by
               putting the ground lower, so it is a scene entry, not a fixed rule)

Any entry may set ``clearance`` (m, surface to surface between an arm capsule and the obstacle).
Without one, power lines take the clearance of the configured rule and other obstacles
``collision.default_clearance``.  All points are in ``boom_base`` (z up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from .config import ConfigError, parse_yaml

#: Radius of an overhead conductor as the collision model sees it (m).
POWER_LINE_RADIUS = 0.02
FEET = 0.3048

#: Concrete-pump industry rule (ACPA / ASME B30.27): 20 ft up to 350 kV, 50 ft above.
INDUSTRY_RULE: tuple[tuple[float, float], ...] = ((350.0, 20 * FEET), (math.inf, 50 * FEET))

#: OSHA 29 CFR 1926.1408 Table A: minimum clearance by nominal voltage (kV, phase to phase).
OSHA_TABLE_A: tuple[tuple[float, float], ...] = (
    (50.0, 10 * FEET), (200.0, 15 * FEET), (350.0, 20 * FEET), (500.0, 25 * FEET),
    (750.0, 35 * FEET), (1000.0, 45 * FEET),
)

OBSTACLE_TYPES = ("box", "sphere", "cylinder", "power_line", "ground")


def power_line_clearance(voltage_kv: float | None, rule: str) -> float:
    """Required clearance (m) from a power line of ``voltage_kv`` under ``rule``.

    An unknown voltage is taken as up to 350 kV, the assumption OSHA 1926.1408(a)(2) allows
    (20 ft); lines over 1000 kV have no table value, and the scene must give a ``clearance``.
    """
    table = INDUSTRY_RULE if rule == "industry" else OSHA_TABLE_A
    volts = 350.0 if voltage_kv is None else voltage_kv
    for limit, clearance in table:
        if volts <= limit:
            return clearance
    raise ConfigError("voltage_kv", f"{volts:g} kV is beyond the {rule} table; set 'clearance'")


@dataclass(frozen=True)
class Obstacle:
    """One obstacle in ``boom_base``.

    ``size`` is the box's full extent; ``radius``/``length`` describe spheres, cylinders and power
    lines; ``start``/``end`` a power line's conductor; ``z`` the ground height.
    """

    name: str
    kind: str
    clearance: float
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    size: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    length: float = 0.0
    start: np.ndarray = field(default_factory=lambda: np.zeros(3))
    end: np.ndarray = field(default_factory=lambda: np.zeros(3))
    z: float = 0.0
    voltage_kv: float | None = None

    @property
    def bounding_radius(self) -> float:
        """Radius of a sphere about ``position`` that contains the obstacle (inf for ground)."""
        if self.kind == "box":
            return float(np.linalg.norm(self.size) / 2.0)
        if self.kind == "sphere":
            return self.radius
        if self.kind == "cylinder":
            return math.hypot(self.radius, self.length / 2.0)
        if self.kind == "power_line":
            return float(np.linalg.norm(self.end - self.start) / 2.0) + POWER_LINE_RADIUS
        return math.inf


def rpy_to_matrix(rpy: Sequence[float]) -> np.ndarray:
    """Rotation matrix of ROS roll-pitch-yaw (fixed axes x, y, z): ``Rz(y) Ry(p) Rx(r)``."""
    roll, pitch, yaw = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def _vector(entry: Mapping[str, Any], key: str, where: str, n: int = 3,
            default: Sequence[float] | None = None, positive: bool = False) -> np.ndarray:
    value = entry.get(key, default)
    if value is None:
        raise ConfigError(f"{where}.{key}", "missing")
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise ConfigError(f"{where}.{key}", f"expected a list of {n} numbers, got {value!r}")
    out = np.empty(n)
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ConfigError(f"{where}.{key}", f"expected finite numbers, got {value!r}")
        if positive and v <= 0:
            raise ConfigError(f"{where}.{key}", f"must be positive, got {value!r}")
        out[i] = float(v)
    return out


def _number(entry: Mapping[str, Any], key: str, where: str, positive: bool = False,
            default: float | None = None) -> float:
    value = entry.get(key, default)
    if value is None:
        raise ConfigError(f"{where}.{key}", "missing")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where}.{key}", f"expected a finite number, got {value!r}")
    if positive and value <= 0:
        raise ConfigError(f"{where}.{key}", f"must be positive, got {value!r}")
    return float(value)


def obstacle_from_mapping(entry: Any, where: str, default_clearance: float,
                          power_line_rule: str) -> Obstacle:
    """Validate one scene entry; errors name it as ``where.field`` (e.g. ``obstacles[2].size``)."""
    if not isinstance(entry, Mapping):
        raise ConfigError(where, f"expected a mapping, got {entry!r}")
    name = entry.get("name")
    if not isinstance(name, str) or not name:
        raise ConfigError(f"{where}.name", "missing or empty")
    kind = entry.get("type")
    if kind not in OBSTACLE_TYPES:
        raise ConfigError(f"{where}.type", f"{kind!r} is not one of {', '.join(OBSTACLE_TYPES)}")
    clearance = entry.get("clearance")
    if clearance is not None:
        clearance = _number(entry, "clearance", where)
        if clearance < 0:
            raise ConfigError(f"{where}.clearance", "must not be negative")
    if kind == "power_line":
        start = _vector(entry, "start", where)
        end = _vector(entry, "end", where)
        if np.linalg.norm(end - start) < 1e-6:
            raise ConfigError(f"{where}.end", "a power line needs distinct start and end points")
        voltage = entry.get("voltage_kv")
        if voltage is not None:
            voltage = _number(entry, "voltage_kv", where, positive=True)
        if clearance is None:
            try:
                clearance = power_line_clearance(voltage, power_line_rule)
            except ConfigError as exc:
                raise ConfigError(f"{where}.voltage_kv", exc.reason) from None
        return Obstacle(name=name, kind=kind, clearance=clearance, position=(start + end) / 2,
                        start=start, end=end, radius=POWER_LINE_RADIUS,
                        length=float(np.linalg.norm(end - start)), voltage_kv=voltage)
    clearance = default_clearance if clearance is None else clearance
    if kind == "ground":
        return Obstacle(name=name, kind=kind, clearance=clearance, z=_number(entry, "z", where))
    position = _vector(entry, "position", where)
    rotation = rpy_to_matrix(_vector(entry, "rpy", where, default=(0.0, 0.0, 0.0)))
    if kind == "box":
        return Obstacle(name=name, kind=kind, clearance=clearance, position=position,
                        rotation=rotation, size=_vector(entry, "size", where, positive=True))
    if kind == "sphere":
        return Obstacle(name=name, kind=kind, clearance=clearance, position=position,
                        radius=_number(entry, "radius", where, positive=True))
    return Obstacle(name=name, kind=kind, clearance=clearance, position=position,
                    rotation=rotation, radius=_number(entry, "radius", where, positive=True),
                    length=_number(entry, "length", where, positive=True))


@dataclass(frozen=True)
class Scene:
    """The obstacles a plan must keep clear of."""

    obstacles: tuple[Obstacle, ...] = ()

    def __len__(self) -> int:
        return len(self.obstacles)

    def names(self) -> list[str]:
        return [o.name for o in self.obstacles]

    def merged(self, others: Sequence[Obstacle]) -> "Scene":
        """This scene plus ``others`` (an entry of ``others`` replaces one with its name)."""
        replaced = {o.name for o in others}
        kept = tuple(o for o in self.obstacles if o.name not in replaced)
        return Scene(kept + tuple(others))


def scene_from_mapping(document: Any, default_clearance: float, power_line_rule: str,
                       source: str = "scene") -> Scene:
    """Validate a scene document (``{'obstacles': [...]}``)."""
    if document is None:
        return Scene()
    if not isinstance(document, Mapping) or "obstacles" not in document:
        raise ConfigError("obstacles", f"{source}: expected a mapping with an 'obstacles' list")
    entries = document["obstacles"] or []
    if not isinstance(entries, list):
        raise ConfigError("obstacles", f"{source}: 'obstacles' must be a list")
    obstacles = tuple(obstacle_from_mapping(e, f"obstacles[{i}]", default_clearance,
                                            power_line_rule) for i, e in enumerate(entries))
    names = [o.name for o in obstacles]
    duplicate = next((n for n in names if names.count(n) > 1), None)
    if duplicate is not None:
        raise ConfigError("obstacles", f"{source}: the name {duplicate!r} is used twice")
    return Scene(obstacles)


def load_scene(path: str | Path, default_clearance: float, power_line_rule: str) -> Scene:
    """Read a scene YAML file; errors name the file and the entry."""
    path = Path(path)
    try:
        document = parse_yaml(path.read_text())
    except OSError as exc:
        raise ConfigError("--obstacles", f"cannot read {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ConfigError("--obstacles", f"{path} is not valid YAML: {exc}".replace("\n", " ")) \
            from None
    try:
        return scene_from_mapping(document, default_clearance, power_line_rule, str(path))
    except ConfigError as exc:
        raise ConfigError(exc.key, f"{path}: {exc.reason}") from None
