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

"""The package builds as a real ament_python package with colcon, as on a Jazzy install."""

import ast
import configparser
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parent.parent
PACKAGE_FILES = ("package.xml", "setup.py", "setup.cfg", "resource", "boom_planner", "config",
                 "launch")


def console_scripts() -> list[str]:
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == "console_scripts":
                    return [ast.literal_eval(e).split("=")[0].strip() for e in value.elts]
    raise AssertionError("setup.py declares no console_scripts")


@pytest.fixture(scope="module")
def install(tmp_path_factory) -> Path:
    colcon = shutil.which("colcon") or str(Path(sys.executable).parent / "colcon")
    workspace = tmp_path_factory.mktemp("ws")
    source = workspace / "src" / "boom_planner"
    source.mkdir(parents=True)
    for name in PACKAGE_FILES:
        path = ROOT / name
        if path.is_dir():
            shutil.copytree(path, source / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(path, source / name)
    build = subprocess.run([colcon, "build", "--base-paths", "src"], cwd=workspace,
                           capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stdout + build.stderr
    return workspace / "install"


def test_package_xml_is_format_3_ament_python_with_the_message_dependencies():
    root = ElementTree.parse(ROOT / "package.xml").getroot()
    assert root.get("format") == "3"
    assert root.findtext("export/build_type") == "ament_python"
    depends = {e.text for e in root.findall("exec_depend")}
    assert {"rclpy", "sensor_msgs", "trajectory_msgs", "geometry_msgs", "std_msgs",
            "visualization_msgs", "diagnostic_msgs", "python3-numpy", "python3-yaml"} <= depends


def test_setup_cfg_puts_scripts_where_ros2_run_looks():
    config = configparser.ConfigParser()
    config.read(ROOT / "setup.cfg")
    assert config["develop"]["script_dir"] == "$base/lib/boom_planner"
    assert config["install"]["install_scripts"] == "$base/lib/boom_planner"


def test_colcon_install_tree(install):
    prefix = install / "boom_planner"
    for script in console_scripts():
        executable = prefix / "lib" / "boom_planner" / script
        assert executable.is_file() and os.access(executable, os.X_OK), script
    share = prefix / "share" / "boom_planner"
    assert (share / "package.xml").is_file()
    for pattern in ("*.yaml", "*.xml"):
        configs = sorted(p.name for p in (share / "config").glob(pattern))
        assert configs == sorted(p.name for p in (ROOT / "config").glob(pattern)), pattern
    assert (share / "config" / "fastdds_discovery.xml").is_file()
    assert (share / "config" / "scenes" / "building.yaml").is_file()
    assert (share / "launch" / "boom.launch.py").is_file()
    assert (prefix / "share" / "ament_index" / "resource_index" / "packages" /
            "boom_planner").is_file()


def test_ament_index_finds_the_package_after_sourcing(install):
    probe = ("from ament_index_python.packages import get_package_share_directory as g; "
             "from boom_planner.config import default_config_path as d; "
             "print(g('boom_planner')); print(d())")
    env = {k: v for k, v in os.environ.items() if k not in ("AMENT_PREFIX_PATH", "PYTHONPATH")}
    out = subprocess.run(["bash", "-c", f'source "{install}/setup.bash" && '
                          f'cd / && "{sys.executable}" -c "{probe}"'],
                         capture_output=True, text=True, env=env, timeout=60)
    assert out.returncode == 0, out.stderr
    share, config = out.stdout.split()
    assert Path(share) == install / "boom_planner" / "share" / "boom_planner"
    assert Path(config) == Path(share) / "config" / "boom_46m.yaml"   # the installed copy
