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

"""Parameters of the single-lever tip jog (``jog.*``): a frozen dataclass and its schema.

The defaults are what :class:`~boom_planner.jog.JogController` uses when a parameter file sets
none.  :data:`JOG_PARAMETERS` are schema entries of :mod:`boom_planner.config` (optional, with
these defaults), so the nodes can declare them with descriptions and ranges like every other
group (at import time this module needs only :mod:`boom_planner.schema`, so
:mod:`boom_planner.config` may import it); :func:`jog_settings_from_params` builds the settings
from flat ``{"jog.x": value}`` parameters and refuses a bad value with a
:class:`~boom_planner.schema.ConfigError` (a ``ValueError``) naming the key.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from .schema import ConfigError, Parameter


@dataclass(frozen=True)
class JogSettings:
    """How the tip jog turns an outlet velocity into joint motion (units in each field)."""

    #: s: a command older than this is stale, and the boom decelerates to rest (MoveIt Servo's
    #: ``incoming_command_timeout``; teleop_tools' key_teleop uses 0.5 s).
    timeout: float = 0.3
    #: m/s: the fastest outlet speed a command may ask for; faster ones are scaled down along
    #: their direction.  Hose-end speed: a worker holds the hose, walking pace and below.
    max_outlet_speed: float = 1.0
    #: m: beyond an obstacle's clearance, where the approach to it starts to slow down.
    slowdown_distance: float = 2.0
    #: m: the boom stops at least this far outside every clearance; also half the spacing of the
    #: samples at which the braking path is checked (so the clearance holds between samples).
    stop_margin: float = 0.05
    #: The least share of the commanded speed the slowdown leaves while the braking path is
    #: clear: the boom creeps up to the stop margin instead of approaching it ever more slowly.
    creep_fraction: float = 0.05
    #: deg: within this distance of its limit a joint that moves towards the limit gives its share
    #: of the motion to the other arms (weighted least norm).
    limit_slowdown_deg: float = 10.0
    #: m/s: largest damping of the least-squares solution (in outlet speed per unit of
    #: normalised joint speed), reached at a singular boom-plane Jacobian (variable damping below
    #: ``singular_value_stop``; above it the solution is exact).
    damping: float = 0.05
    #: m/rad: the smallest singular value of the boom-plane Jacobian d(R, z)/d(arm joints), the
    #: outlet's motion per radian in the direction the arms move it least, below which a motion
    #: that lowers it slows down (46 m boom: 15 m/rad at work, 4.5 with the outlet 44 m out) ...
    singular_value_slowdown: float = 3.0
    #: m/rad: ... and at which it stops (the stretched boom cannot reach further out; 0.7 m/rad
    #: with every arm within 5 deg of straight).
    singular_value_stop: float = 0.5
    #: Share of each joint's speed limit that the null-space motion towards low Eq. 11, Eq. 12
    #: and joint-limit cost may use at full commanded speed (it saturates there; 0: no
    #: null-space motion).
    nullspace_gain: float = 0.2
    #: Weight of the joint-limit cost in the null-space objective, beside the profile's tilt
    #: (Eq. 11) and obstacle (Eq. 12) alphas.
    joint_limit_weight: float = 1.0
    #: Most configurations checked along one braking path; a longer path is sampled more
    #: coarsely and keeps a correspondingly larger margin.
    max_check_samples: int = 48


def _p(name: str, kind: str, description: str, low: float, high: float) -> Parameter:
    default = JogSettings.__dataclass_fields__[name].default
    return Parameter(f"jog.{name}", kind, description, low=low, high=high, required=False,
                     default=default)


#: The ``jog.*`` parameter group (optional; the defaults of :class:`JogSettings`).
JOG_PARAMETERS: tuple[Parameter, ...] = (
    _p("timeout", "float", "A jog command older than this (s) is stale: the boom decelerates "
       "to rest", 0.01, 10.0),
    _p("max_outlet_speed", "float", "Fastest outlet speed a jog may command (m/s)", 0.01, 5.0),
    _p("slowdown_distance", "float", "Distance beyond an obstacle's clearance where a jog "
       "towards it starts to slow down (m)", 0.05, 50.0),
    _p("stop_margin", "float", "A jog stops at least this far outside every clearance (m)",
       0.005, 1.0),
    _p("creep_fraction", "float", "Least share of the commanded speed the slowdown leaves "
       "while the braking path is clear", 0.0, 1.0),
    _p("limit_slowdown_deg", "float", "Within this distance of its limit (deg) a joint hands "
       "its share of a jog to the other arms", 0.1, 90.0),
    _p("damping", "float", "Largest damping of the jog's least-squares solution (m/s)",
       0.0, 10.0),
    _p("singular_value_slowdown", "float", "Smallest singular value of the boom-plane "
       "Jacobian (m/rad) below which a jog that lowers it slows down", 1e-3, 1000.0),
    _p("singular_value_stop", "float", "Smallest singular value (m/rad) at which such a jog "
       "stops", 0.0, 1000.0),
    _p("nullspace_gain", "float", "Share of each joint's speed limit that the null-space "
       "motion (tilt, obstacle distance, joint limits) may use", 0.0, 1.0),
    _p("joint_limit_weight", "float", "Weight of the joint-limit cost in the null-space "
       "objective", 0.0, 1e3),
    _p("max_check_samples", "int", "Most configurations checked along one braking path",
       2, 10000),
)


def jog_settings_from_params(params: Mapping[str, Any]) -> JogSettings:
    """:class:`JogSettings` from flat parameters; keys outside ``jog.*`` are ignored, missing
    ones take their defaults, and a bad or unknown ``jog.*`` key raises ``ConfigError``."""
    # Imported here: config.schema() may list JOG_PARAMETERS, so config imports this module.
    from .config import check_value
    known = {p.name: p for p in JOG_PARAMETERS}
    unknown = sorted(k for k in params if k.startswith("jog.") and k not in known)
    if unknown:
        raise ConfigError(unknown[0], f"unknown jog parameter; known: {', '.join(known)}")
    values = {p.name.split(".", 1)[1]: check_value(p, params[p.name]) for p in JOG_PARAMETERS
              if p.name in params}
    settings = JogSettings(**values)
    if settings.singular_value_stop >= settings.singular_value_slowdown:
        raise ConfigError("jog.singular_value_stop", f"{settings.singular_value_stop:g} must be "
                          f"below jog.singular_value_slowdown "
                          f"({settings.singular_value_slowdown:g})")
    if settings.stop_margin >= settings.slowdown_distance:
        raise ConfigError("jog.stop_margin", f"{settings.stop_margin:g} m must be below "
                          f"jog.slowdown_distance ({settings.slowdown_distance:g} m)")
    return settings
