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

"""The launch file's own logic (``launch`` and ``launch_ros`` are not on PyPI): its argument
checks run before any node starts, and each node's exit shuts the launch down."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from boom_planner.launch_checks import (LaunchArgumentError, check_obstacles_file,
                                        check_params_file)

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "launch" / "boom.launch.py"


def test_a_missing_params_file_stops_the_launch_with_its_name():
    with pytest.raises(LaunchArgumentError, match=r"params_file:=/nonexistent.yaml is not a file"):
        check_params_file("/nonexistent.yaml")


def test_a_malformed_params_file_is_refused(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("not: [a, parameter file\n")
    with pytest.raises(LaunchArgumentError, match="params_file"):
        check_params_file(str(bad))


def test_the_shipped_params_files_pass():
    for name in ("boom_46m.yaml", "paper_sim.yaml"):
        assert check_params_file(str(ROOT / "config" / name)).name == name


def test_obstacles_file_checks(tmp_path):
    check_obstacles_file("")
    check_obstacles_file(str(ROOT / "config" / "scenes" / "building.yaml"))
    with pytest.raises(LaunchArgumentError, match="obstacles_file:=/nope.yaml is not a file"):
        check_obstacles_file("/nope.yaml")
    bad = tmp_path / "scene.yaml"
    bad.write_text("obstacles:\n  - name: x\n    type: box\n")
    with pytest.raises(LaunchArgumentError, match="obstacles_file"):
        check_obstacles_file(str(bad))


def test_the_launch_file_checks_first_and_shuts_down_when_a_node_exits():
    tree = ast.parse(LAUNCH.read_text())
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)]
    names = [getattr(c.func, "id", getattr(c.func, "attr", "")) for c in calls]
    nodes_fn = next(f for f in tree.body if isinstance(f, ast.FunctionDef) and f.name == "nodes")
    body = [getattr(getattr(n, "func", None), "id", "") for n in ast.walk(nodes_fn)
            if isinstance(n, ast.Call)]
    assert body.index("check_params_file") < body.index("Node")
    assert body.index("check_obstacles_file") < body.index("Node")
    node_calls = [c for c in calls if getattr(c.func, "id", "") == "Node"]
    assert len(node_calls) == 2
    for call in node_calls:
        on_exit = [k.value for k in call.keywords if k.arg == "on_exit"]
        assert on_exit and getattr(on_exit[0].func, "id", "") == "Shutdown"
    assert "OpaqueFunction" in names


def test_the_launch_sets_the_discovery_profile_before_the_nodes_start():
    tree = ast.parse(LAUNCH.read_text())
    nodes_fn = next(f for f in tree.body if isinstance(f, ast.FunctionDef) and f.name == "nodes")
    calls = [n for n in ast.walk(nodes_fn) if isinstance(n, ast.Call)]
    applied = [c for c in calls if getattr(c.func, "attr", "") == "apply"]
    started = [c for c in calls if getattr(c.func, "id", "") == "Node"]
    assert [ast.unparse(c) for c in applied] == [
        "discovery_profile.apply(getattr(context, 'environment', os.environ))"]
    assert applied[0].lineno < min(c.lineno for c in started)
