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

"""Planner configuration: one schema for every parameter, read from a ROS 2 parameter file.

The same YAML file (``/**: ros__parameters: ...``) is loaded by ``boom-plan --config`` and by the
nodes with ``--params-file``.  ROS parameters cannot nest lists, so per-joint and per-arm values
are
parallel arrays.  :data:`PARAMETERS` is the single schema (name, type, description, range) that
both the CLI validation here and the nodes' parameter descriptors are built from, in the spirit
of ``generate_parameter_library``.

Every failure raises :class:`ConfigError` naming the offending key, so callers can print one line
and exit 2 (CLI) or refuse a ``set_parameters`` call (nodes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from .hydraulics import HYDRAULICS_PARAMETERS, HydraulicsModel
from .jog_settings import JOG_PARAMETERS
from .schema import ConfigError, Parameter


N_JOINTS_PER_ARM_OFFSET = 1  # joints = slew + one per arm


def _p(name: str, kind: str, description: str, **kw: Any) -> Parameter:
    return Parameter(name, kind, description, **kw)


#: Every parameter of the planning core.  Nodes add their own (frame_id, max_state_age, ...).
PARAMETERS: tuple[Parameter, ...] = (
    _p("boom.joint_names", "str[]", "Joint names [slew, arm_1 .. arm_n]", length="joints"),
    _p("boom.arm_lengths", "float[]", "Arm lengths l1..ln (m), Section 5/6", low=0.1, high=100.0,
       length="arms"),
    _p("boom.arm_masses", "float[]", "Arm masses incl. pipe and concrete (kg), for f3 tilt",
       low=0.0, high=1e6, length="arms"),
    _p("boom.joint_min_deg", "float[]", "Lower joint limits (deg), Table 1", low=-360.0,
       high=360.0, length="joints"),
    _p("boom.joint_max_deg", "float[]", "Upper joint limits (deg), Table 1", low=-360.0,
       high=360.0, length="joints"),
    _p("boom.base_height", "float", "Height of the arm-1 pivot above boom_base (m)", low=-50.0,
       high=50.0),
    _p("boom.link_radius", "float", "Collision capsule radius of an arm (m)", low=0.0, high=5.0),
    _p("boom.ground_depth", "float", "Depth of the ground below boom_base (m): the arm-1 pivot's "
       "height above the ground the truck stands on; the nodes keep the boom above it unless "
       "the scene file has a ground of its own", low=0.0, high=100.0),
    _p("boom.transport_pose_deg", "float[]", "Folded transport configuration (deg)",
       length="joints", low=-360.0, high=360.0),
    _p("pso.algorithm", "str", "improved (Eq. 5-7) or standard (Eq. 4) PSO",
       choices=("improved", "standard")),
    _p("pso.particles", "int", "Swarm size N", low=2, high=10000),
    _p("pso.iterations", "int", "Maximal iteration count Tmax", low=1, high=100000),
    _p("pso.w0", "float", "Initial inertia weight w0 (Eq. 4/5)", low=0.0, high=2.0),
    _p("pso.c1", "float", "Cognitive coefficient c1 (Eq. 4)", low=0.0, high=4.0),
    _p("pso.c2", "float", "Social coefficient c2 (Eq. 4)", low=0.0, high=4.0),
    _p("pso.inertia_schedule", "str", "Eq. 5 reading of the improved PSO: paper "
       "w0 (1 + cos(t/Tmax))/2 as printed, or half_cosine w0 (1 + cos(pi t/Tmax))/2 (w to 0)",
       choices=("paper", "half_cosine")),
    _p("pso.eq7_reading", "str", "Eq. 7 reading of the improved PSO: times_c (factor "
       "(1 - |p - x|/span)^2 multiplies c1, c2), instead_of_c (the factor alone, no c1, c2) or "
       "literal (((1 - |p - x|)/span)^2 as printed, angles in degrees, no c1, c2)",
       choices=("times_c", "instead_of_c", "literal")),
    _p("pso.warm_start_fraction", "float", "Share of the swarm seeded around the start",
       low=0.0, high=1.0),
    _p("pso.warm_start_spread_deg", "float", "Std-dev of the warm-start seeding (deg)",
       low=0.0, high=180.0),
    _p("pso.stall_iterations", "int", "Stop after this many iterations without improvement "
       "(0: run all Tmax)", low=0, high=100000),
    _p("pso.stall_tolerance", "float", "Relative improvement of the best fitness below which "
       "an iteration counts as no improvement", low=0.0, high=1.0),
    _p("weights.profile", "str", "Weight profile of Eq. 14", choices=("energy", "tilt",
                                                                      "balanced")),
    _p("weights.energy", "float[]", "alpha [f1, f2, f3, f4] of the energy profile (Fig. 4)",
       low=0.0, high=1e3, length=4),
    _p("weights.tilt", "float[]", "alpha [f1, f2, f3, f4] of the tilt profile (Fig. 5)",
       low=0.0, high=1e3, length=4),
    _p("weights.balanced", "float[]", "alpha [f1, f2, f3, f4] of the balanced profile (Fig. 6)",
       low=0.0, high=1e3, length=4),
    _p("weights.flexibility_discord_factor", "float", "lambda of Eq. 10 for discordant joints",
       low=1.0, high=1e3),
    _p("collision.default_clearance", "float", "Clearance of obstacles that set none (m)",
       low=0.0, high=100.0),
    _p("collision.influence_distance", "float", "Distance beyond clearance where f4 acts (m)",
       low=0.01, high=100.0),
    _p("collision.self_clearance", "float", "How far from crossing each other non-adjacent arms "
       "of a goal configuration stay (m)", low=0.0, high=10.0),
    _p("collision.stack_angle_deg", "float", "Arms nearer parallel than this are stacked (deg)",
       low=0.0, high=45.0),
    _p("collision.power_line_rule", "str", "Power-line clearance table",
       choices=("industry", "osha")),
    _p("trajectory.sample_period", "float", "Time between trajectory points (s)", low=0.01,
       high=0.1),
    _p("trajectory.max_points", "int", "Most points a published trajectory has; long motions "
       "are sampled more coarsely (each message stays within one 64 KB datagram)", low=10,
       high=100000),
    _p("trajectory.check_step", "float", "Most an arm point moves between checked samples (m)",
       low=0.001, high=0.5),
    _p("trajectory.path_search_extensions", "int", "Tree extensions of the via-point search "
       "when the direct and staged paths collide (0: no search)", low=0, high=100000),
    _p("trajectory.max_velocity_deg", "float[]", "Joint speed limits (deg/s)", low=1e-3,
       high=180.0, length="joints"),
    _p("trajectory.max_acceleration_deg", "float[]", "Joint acceleration limits (deg/s^2)",
       low=1e-3, high=360.0, length="joints"),
)


def schema() -> tuple[Parameter, ...]:
    """All parameters: the core's, the hydraulics model's (``hydraulics.*``) and the tip jog's
    (``jog.*``)."""
    return PARAMETERS + HYDRAULICS_PARAMETERS + JOG_PARAMETERS


@dataclass(frozen=True)
class BoomGeometry:
    """The boom of Section 2: slew + n planar arms (Table 1 conventions), angles in radians."""

    joint_names: tuple[str, ...]
    arm_lengths: np.ndarray
    arm_masses: np.ndarray
    joint_min: np.ndarray
    joint_max: np.ndarray
    base_height: float
    link_radius: float
    transport_pose: np.ndarray
    ground_depth: float

    @property
    def n_arms(self) -> int:
        return int(self.arm_lengths.size)

    @property
    def n_joints(self) -> int:
        return self.n_arms + 1

    @property
    def reach(self) -> float:
        return float(self.arm_lengths.sum())


@dataclass(frozen=True)
class PSOSettings:
    """Section 5 settings of the (improved) PSO."""

    algorithm: str = "improved"
    particles: int = 40
    iterations: int = 150
    w0: float = 0.729
    c1: float = 1.49
    c2: float = 1.49
    inertia_schedule: str = "paper"
    eq7_reading: str = "times_c"
    warm_start_fraction: float = 0.5
    warm_start_spread_deg: float = 10.0
    stall_iterations: int = 3
    stall_tolerance: float = 1e-4


@dataclass(frozen=True)
class Weights:
    """alpha_i of Eq. 14 for [f1 energy, f2 flexibility, f3 tilt, f4 obstacle]."""

    energy: float
    flexibility: float
    tilt: float
    obstacle: float
    discord_factor: float = 4.0


@dataclass(frozen=True)
class CollisionSettings:
    """Clearances, the f4 influence distance (Eq. 12) and the self-collision rule."""

    default_clearance: float = 0.5
    influence_distance: float = 3.0
    self_clearance: float = 0.1
    stack_angle_deg: float = 10.0
    power_line_rule: str = "industry"


@dataclass(frozen=True)
class TrajectorySettings:
    """Sampling, checking and the operator's speed and acceleration caps of trajectories."""

    sample_period: float
    max_points: int
    check_step: float
    path_search_extensions: int
    max_velocity: np.ndarray       # rad/s per joint
    max_acceleration: np.ndarray   # rad/s^2 per joint


@dataclass(frozen=True)
class PlannerConfig:
    """Everything the planning core needs, validated."""

    boom: BoomGeometry
    pso: PSOSettings
    weights: Weights
    profiles: Mapping[str, Weights]
    collision: CollisionSettings
    trajectory: TrajectorySettings
    hydraulics: HydraulicsModel
    params: Mapping[str, Any] = field(repr=False, default_factory=dict)

    def with_profile(self, name: str) -> "PlannerConfig":
        """The same configuration with another weight profile (energy | tilt | balanced)."""
        if name not in self.profiles:
            raise ConfigError("weights.profile", f"unknown profile {name!r}; choose one of "
                              f"{', '.join(sorted(self.profiles))}")
        params = dict(self.params)
        params["weights.profile"] = name
        return _replace(self, weights=self.profiles[name], params=params)

    def with_algorithm(self, algorithm: str) -> "PlannerConfig":
        """The same configuration with the standard or improved PSO."""
        if algorithm not in ("improved", "standard"):
            raise ConfigError("pso.algorithm", f"unknown algorithm {algorithm!r}")
        params = dict(self.params)
        params["pso.algorithm"] = algorithm
        return _replace(self, pso=_replace(self.pso, algorithm=algorithm), params=params)


def _replace(obj: Any, **changes: Any) -> Any:
    from dataclasses import replace
    return replace(obj, **changes)


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{'boom': {'arm_lengths': [...]}}`` -> ``{'boom.arm_lengths': [...]}`` (ROS naming)."""
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


#: libyaml's parser where PyYAML has it (PyPI's wheels and Debian's python3-yaml do), else the
#: pure-Python one: the same documents, a boom's parameter file parsed in 3 instead of 25 ms, which
#: every ``boom-plan`` process pays before its plan.
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def parse_yaml(text: str) -> Any:
    """``text`` parsed as ``yaml.safe_load`` does (plain data only), with libyaml if present."""
    return yaml.load(text, Loader=_SAFE_LOADER)


def read_parameter_file(path: str | Path) -> dict[str, Any]:
    """Read a ROS 2 parameter file and return its parameters, flattened.

    Accepts ``/**:``, or one node name, with a ``ros__parameters`` mapping.  Parameters of several
    node sections are merged in file order.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError("--config", f"cannot read {path}: {exc.strerror}") from None
    try:
        document = parse_yaml(text)
    except yaml.YAMLError as exc:
        raise ConfigError("--config", f"{path} is not valid YAML: {exc}".replace("\n", " ")) \
            from None
    if not isinstance(document, Mapping):
        raise ConfigError("--config", f"{path} is not a ROS 2 parameter file (no mapping)")
    flat: dict[str, Any] = {}
    for node_name, section in document.items():
        if not isinstance(section, Mapping) or "ros__parameters" not in section:
            raise ConfigError(str(node_name), f"{path}: expected '{node_name}: ros__parameters:'")
        parameters = section["ros__parameters"]
        if not isinstance(parameters, Mapping):
            raise ConfigError(f"{node_name}.ros__parameters", "must be a mapping")
        flat.update(flatten(parameters))
    return flat


def _finite_number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(key, f"expected a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ConfigError(key, f"must be finite, got {value!r}")
    return number


def check_value(param: Parameter, value: Any, n_arms: int | None = None) -> Any:
    """Validate one value against its schema entry; return it normalised (floats, tuples)."""
    key = param.name
    if param.kind in ("float", "int"):
        number = _finite_number(key, value)
        if param.kind == "int":
            if number != int(number):
                raise ConfigError(key, f"expected an integer, got {value!r}")
            number = int(number)
        _check_range(param, number, key)
        return number
    if param.kind == "str":
        if not isinstance(value, str):
            raise ConfigError(key, f"expected a string, got {value!r}")
        if param.choices and value not in param.choices:
            raise ConfigError(key, f"{value!r} is not one of {', '.join(param.choices)}")
        return value
    if not isinstance(value, (list, tuple)):
        raise ConfigError(key, f"expected a list, got {value!r}")
    expected = _expected_length(param, n_arms)
    if expected is not None and len(value) != expected:
        basis = {"arms": " (one per arm of boom.arm_lengths)",
                 "joints": " (slew + one per arm of boom.arm_lengths)"}.get(str(param.length), "")
        raise ConfigError(key, f"expected {expected} values{basis}, got {len(value)}")
    if param.kind == "str[]":
        if not all(isinstance(v, str) and v for v in value):
            raise ConfigError(key, "expected non-empty strings")
        if len(set(value)) != len(value):
            raise ConfigError(key, "names must be unique")
        return tuple(value)
    numbers = []
    for i, v in enumerate(value):
        number = _finite_number(f"{key}[{i}]", v)
        _check_range(param, number, f"{key}[{i}]")
        numbers.append(number)
    return tuple(numbers)


def _check_range(param: Parameter, number: float, key: str) -> None:
    if param.low is not None and number < param.low:
        raise ConfigError(key, f"{number:g} is below the minimum {param.low:g}")
    if param.high is not None and number > param.high:
        raise ConfigError(key, f"{number:g} is above the maximum {param.high:g}")


def _expected_length(param: Parameter, n_arms: int | None) -> int | None:
    if isinstance(param.length, int):
        return param.length
    if n_arms is None:
        return None
    if param.length == "arms":
        return n_arms
    if param.length == "joints":
        return n_arms + N_JOINTS_PER_ARM_OFFSET
    return None


def validate(params: Mapping[str, Any]) -> dict[str, Any]:
    """Check every schema parameter in ``params``; return the normalised values.

    Unknown keys are left alone (nodes carry parameters of their own).
    """
    checked: dict[str, Any] = {}
    lengths = params.get("boom.arm_lengths")
    n_arms = len(lengths) if isinstance(lengths, (list, tuple)) else None
    if n_arms is not None and n_arms < 2:
        raise ConfigError("boom.arm_lengths", "a boom needs at least 2 arms")
    for param in schema():
        if param.name not in params:
            if param.required:
                raise ConfigError(param.name, "missing")
            checked[param.name] = param.default
            continue
        checked[param.name] = check_value(param, params[param.name], n_arms)
    low = np.asarray(checked["boom.joint_min_deg"])
    high = np.asarray(checked["boom.joint_max_deg"])
    bad = np.flatnonzero(low >= high)
    if bad.size:
        i = int(bad[0])
        raise ConfigError("boom.joint_min_deg", f"joint {i} minimum {low[i]:g} is not below its "
                          f"maximum {high[i]:g} (boom.joint_max_deg)")
    pose = np.asarray(checked["boom.transport_pose_deg"])
    outside = np.flatnonzero((pose < low) | (pose > high))
    if outside.size:
        i = int(outside[0])
        raise ConfigError("boom.transport_pose_deg", f"joint {i} at {pose[i]:g} deg is outside "
                          f"its limits [{low[i]:g}, {high[i]:g}]")
    return {**dict(params), **checked}


def config_from_params(params: Mapping[str, Any]) -> PlannerConfig:
    """Build a :class:`PlannerConfig` from flat parameters (validated here)."""
    p = validate(params)
    rad = np.deg2rad
    boom = BoomGeometry(
        joint_names=p["boom.joint_names"],
        arm_lengths=np.asarray(p["boom.arm_lengths"], dtype=float),
        arm_masses=np.asarray(p["boom.arm_masses"], dtype=float),
        joint_min=rad(np.asarray(p["boom.joint_min_deg"], dtype=float)),
        joint_max=rad(np.asarray(p["boom.joint_max_deg"], dtype=float)),
        base_height=p["boom.base_height"],
        link_radius=p["boom.link_radius"],
        transport_pose=rad(np.asarray(p["boom.transport_pose_deg"], dtype=float)),
        ground_depth=p["boom.ground_depth"],
    )
    pso = PSOSettings(**{k.split(".", 1)[1]: p[k] for k in p if k.startswith("pso.")
                         and k.split(".", 1)[1] in PSOSettings.__dataclass_fields__})
    discord = p["weights.flexibility_discord_factor"]
    profiles = {name: Weights(*p[f"weights.{name}"], discord_factor=discord)
                for name in ("energy", "tilt", "balanced")}
    collision = CollisionSettings(
        default_clearance=p["collision.default_clearance"],
        influence_distance=p["collision.influence_distance"],
        self_clearance=p["collision.self_clearance"],
        stack_angle_deg=p["collision.stack_angle_deg"],
        power_line_rule=p["collision.power_line_rule"],
    )
    trajectory = TrajectorySettings(
        sample_period=p["trajectory.sample_period"],
        max_points=p["trajectory.max_points"],
        check_step=p["trajectory.check_step"],
        path_search_extensions=p["trajectory.path_search_extensions"],
        max_velocity=rad(np.asarray(p["trajectory.max_velocity_deg"], dtype=float)),
        max_acceleration=rad(np.asarray(p["trajectory.max_acceleration_deg"], dtype=float)),
    )
    return PlannerConfig(boom=boom, pso=pso, weights=profiles[p["weights.profile"]],
                         profiles=profiles, collision=collision, trajectory=trajectory,
                         hydraulics=HydraulicsModel(boom, p), params=p)


def load_config(path: str | Path) -> PlannerConfig:
    """Read and validate a parameter file (``config/boom_46m.yaml`` and the like)."""
    return config_from_params(read_parameter_file(path))


def default_config_path(name: str = "boom_46m.yaml") -> Path:
    """Path of a shipped config file: in the source tree, else in the installed share directory
    (``share/boom_planner/config``, found through the ament index)."""
    source = Path(__file__).resolve().parent.parent / "config" / name
    if source.is_file():
        return source
    try:
        from ament_index_python.packages import get_package_share_directory
        installed = Path(get_package_share_directory("boom_planner")) / "config" / name
    except (ImportError, LookupError, OSError):  # no ament index, or the package not in it
        installed = None
    if installed is not None and installed.is_file():
        return installed
    raise ConfigError("--config", f"cannot find the shipped config {name}; give --config")
