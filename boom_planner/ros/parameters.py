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

"""Node parameters from the core schema: declaration with descriptors, the shipped defaults.

Every parameter of the core schema (:func:`boom_planner.config.schema`) is declared with a
``ParameterDescriptor`` (description, ``FloatingPointRange``/``IntegerRange`` from the schema's
bounds, ``read_only`` for the machine's geometry).  The declared defaults are the values of the
shipped ``config/boom_46m.yaml``, so a node started without ``--params-file`` runs the 46 m boom,
and ``--ros-args --params-file X`` overrides them, exactly as ``boom-plan --config X`` reads X.
"""

from __future__ import annotations

import array
from pathlib import Path
from typing import Any, Callable

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.node import Node

from boom_planner.config import ConfigError, default_config_path, read_parameter_file, schema
from boom_planner.schema import Parameter


class StartupError(Exception):
    """A node cannot start; the message names the parameter (printed as one line, exit 2)."""


def default_params_file(name: str = "boom_46m.yaml") -> Path:
    """The shipped parameter file (source tree or installed ``share/boom_planner/config``)."""
    try:
        return default_config_path(name)
    except ConfigError as exc:
        raise StartupError(str(exc)) from None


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


def plain(value: Any) -> Any:
    """A parameter value as the core schema takes it: rclpy hands array parameters over as
    ``array.array`` (doubles, integers) or tuples, the schema validates lists."""
    if isinstance(value, (array.array, tuple)):
        return list(value)
    return value


def declare(node: Node, name: str, default: Any, descriptor: ParameterDescriptor) -> Any:
    """Declare one parameter; a wrong-typed or out-of-range override becomes a StartupError."""
    try:
        return plain(node.declare_parameter(name, default, descriptor).value)
    except ParameterException as exc:
        # InvalidParameterTypeException (e.g. ``1`` where a double is declared: write ``1.0``)
        # and InvalidParameterValueException (outside the descriptor's range).
        raise StartupError(f"parameter {name}: {exc}") from None


def declare_core_parameters(node: Node, read_only: Callable[[str], bool],
                            groups: tuple[str, ...] | None = None) -> dict[str, Any]:
    """Declare the core schema parameters (those of ``groups``, e.g. ``("boom", "hydraulics")``,
    or all); returns ``{name: value}`` of the whole schema after overrides, the undeclared ones
    at the shipped defaults (a node declares only the parameters it uses)."""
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
        if groups is not None and param.name.split(".", 1)[0] not in groups:
            values[param.name] = default
            continue
        values[param.name] = declare(node, param.name, _ros_default(param, default),
                                     _descriptor(param, read_only(param.name)))
    return values


def core_names() -> list[str]:
    return [p.name for p in schema()]
