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

"""Checks the launch file runs before it starts any node (importable without ``launch``).

``ros2 launch`` only warns about a ``--params-file`` that is not a file and starts the nodes on
their built-in defaults: on a truck that means planning with the wrong boom.  These checks turn
such a launch into one clear error before anything moves.
"""

from __future__ import annotations

from pathlib import Path

from .config import ConfigError, read_parameter_file
from .scene import load_scene


class LaunchArgumentError(ValueError):
    """A launch argument that must stop the launch; the message names it."""


def check_params_file(path: str) -> Path:
    """``params_file`` must be a readable ROS 2 parameter file of the boom."""
    file = Path(path)
    if not file.is_file():
        raise LaunchArgumentError(f"params_file:={path} is not a file; refusing to start the "
                                  f"boom on built-in defaults")
    try:
        read_parameter_file(file)
    except ConfigError as exc:
        raise LaunchArgumentError(f"params_file:={path}: {exc.reason}") from None
    return file


def check_obstacles_file(path: str) -> None:
    """``obstacles_file`` (optional) must be a valid scene file when it is given."""
    if not path:
        return
    if not Path(path).is_file():
        raise LaunchArgumentError(f"obstacles_file:={path} is not a file")
    try:
        load_scene(path, 0.5, "industry")
    except ConfigError as exc:
        raise LaunchArgumentError(f"obstacles_file:={path}: {exc.reason}") from None
