"""Helpers shared by the nodes: parameter declaration from the core schema, topics, conversions.

Parameters
----------
Every parameter of the core schema (:func:`boom_planner.config.schema`) is declared with a
``ParameterDescriptor`` (description, ``FloatingPointRange``/``IntegerRange`` from the schema's
bounds, ``read_only`` for the machine's geometry).  The declared defaults are the values of the
shipped ``config/boom_46m.yaml``, so a node started without ``--params-file`` runs the 46 m boom,
and ``--ros-args --params-file X`` overrides them, exactly as ``boom-plan --config X`` reads X.

Topics
------
Names and QoS come from :data:`boom_planner.bag.topics.TOPICS` (one table for the nodes and the
recorder).  The leading ``/`` is dropped so that ``--ros-args -r __ns:=/truck_2`` moves every boom
topic into the namespace; in the root namespace the names are those of the table.
"""

from __future__ import annotations

import importlib
import math
import signal
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import rclpy
from builtin_interfaces.msg import Duration, Time
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions

from boom_planner.bag.topics import TOPICS
from boom_planner.config import (ConfigError, Parameter, default_config_path, read_parameter_file,
                                 schema)

#: Optional core modules that register parameters of their own with ``register_schema``.
OPTIONAL_CORE_MODULES = ("boom_planner.hydraulics",)


class StartupError(Exception):
    """A node cannot start; the message names the parameter (printed as one line, exit 2)."""


def load_optional_core() -> None:
    """Import core modules that extend the schema (hydraulics), when they exist."""
    for name in OPTIONAL_CORE_MODULES:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:   # the module exists but one of *its* imports is missing
                raise


def default_params_file(name: str = "boom_46m.yaml") -> Path:
    """The shipped parameter file (source tree or installed ``share/boom_planner/config``)."""
    try:
        return default_config_path(name)
    except ConfigError as exc:
        raise StartupError(str(exc)) from None


def topic(name: str) -> tuple[str, QoSProfile]:
    """(relative topic name, QoS) of a boom topic from the shared table."""
    spec = TOPICS[name]
    return spec.name.lstrip("/"), spec.qos


def _descriptor(param: Parameter, read_only: bool) -> ParameterDescriptor:
    text = param.description
    if param.low is not None or param.high is not None:
        text += f" [{param.low:g} .. {param.high:g}]"
    if param.choices:
        text += f" (one of: {', '.join(param.choices)})"
    descriptor = ParameterDescriptor(description=text, read_only=read_only)
    if param.kind == "float" and param.low is not None and param.high is not None:
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=float(param.low), to_value=float(param.high), step=0.0)]
    elif param.kind == "int" and param.low is not None and param.high is not None:
        descriptor.integer_range = [IntegerRange(
            from_value=int(param.low), to_value=int(param.high), step=0)]
    if param.choices:
        descriptor.additional_constraints = "one of: " + ", ".join(param.choices)
    return descriptor


def _ros_default(param: Parameter, value: Any) -> Any:
    """The default in the Python type rclpy infers the parameter type from."""
    if param.kind == "float":
        return float(value)
    if param.kind == "int":
        return int(value)
    if param.kind == "float[]":
        return [float(v) for v in value]
    if param.kind == "str[]":
        return [str(v) for v in value]
    return str(value)


def declare(node: Node, name: str, default: Any, descriptor: ParameterDescriptor) -> Any:
    """Declare one parameter; a wrong-typed or out-of-range override becomes a StartupError."""
    try:
        return node.declare_parameter(name, default, descriptor).value
    except ParameterException as exc:
        # InvalidParameterTypeException (e.g. ``1`` where a double is declared: write ``1.0``)
        # and InvalidParameterValueException (outside the descriptor's range).
        raise StartupError(f"parameter {name}: {exc}") from None


def declare_core_parameters(node: Node, read_only: Callable[[str], bool]) -> dict[str, Any]:
    """Declare every core schema parameter; returns ``{name: value}`` after overrides."""
    load_optional_core()
    try:
        defaults = read_parameter_file(default_params_file())
    except ConfigError as exc:
        raise StartupError(f"shipped parameter file: {exc}") from None
    values: dict[str, Any] = {}
    for param in schema():
        default = defaults.get(param.name, param.default)
        if default is None:
            raise StartupError(f"parameter {param.name}: no default in "
                               f"{default_params_file().name}")
        values[param.name] = declare(node, param.name, _ros_default(param, default),
                                     _descriptor(param, read_only(param.name)))
    return values


def core_names() -> list[str]:
    return [p.name for p in schema()]


def to_duration(seconds: float) -> Duration:
    sec = math.floor(seconds)
    nanosec = int(round((seconds - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return Duration(sec=int(sec), nanosec=nanosec)


def from_duration(d: Duration) -> float:
    return d.sec + d.nanosec * 1e-9


def stamp_seconds(t: Time) -> float:
    return t.sec + t.nanosec * 1e-9


def stamp_text(t: Time) -> str:
    """A header stamp as ``sec.nanosec`` (the goal key the remote controller matches on)."""
    return f"{t.sec}.{t.nanosec:09d}"


def quaternion_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    """Rotation matrix of a (normalised here) quaternion; ValueError for a zero quaternion."""
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(norm) or norm < 1e-9:
        raise ValueError("orientation is not a valid quaternion")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def joint_vector(names: Sequence[str], positions: Sequence[float],
                 wanted: Sequence[str]) -> np.ndarray:
    """Positions of ``wanted`` joints from a by-name message; ValueError saying what is wrong."""
    if len(names) != len(positions):
        raise ValueError(f"joint state has {len(names)} names but {len(positions)} positions")
    index: Mapping[str, int] = {n: i for i, n in enumerate(names)}
    missing = [n for n in wanted if n not in index]
    if missing:
        raise ValueError(f"joint state lacks {', '.join(missing)}")
    q = np.array([positions[index[n]] for n in wanted], dtype=float)
    if not np.all(np.isfinite(q)):
        raise ValueError("joint state has a non-finite position")
    return q


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def init_for_spinning(args: list[str] | None) -> None:
    """``rclpy.init`` for a node's main(): SIGINT and SIGTERM end the spin as KeyboardInterrupt.

    With rclpy's own handlers the context is shut down from the signal while executor threads
    may be inside a callback; a timer publishing then fails ("publisher's context is invalid")
    and rclpy prints the lost task's exception at exit.  Here the main thread leaves the spin
    first, :func:`stop_spinning` lets the running callbacks finish, then the context goes.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)


def stop_spinning(executor: Executor | None, node: Node | None) -> None:
    """Shut the executor down (waiting for running callbacks), destroy the node, shut down."""
    if executor is not None:
        executor.shutdown()
    if node is not None:
        node.destroy_node()
    rclpy.try_shutdown()
