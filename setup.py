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

"""ament_python package definition (the layout `ros2 pkg create --build-type ament_python`
makes)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "boom_planner"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*", "bench", "bench.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml") + glob("config/*.xml")),
        (f"share/{PACKAGE}/config/scenes", glob("config/scenes/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
    ],
    install_requires=["setuptools", "numpy", "pyyaml", "python-fcl", "rosbags"],
    zip_safe=True,
    maintainer="boom_planner maintainers",
    maintainer_email="boom-planner@example.com",
    description="Improved-PSO trajectory planning for concrete-pump booms (Jin & Wu 2013).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "boom-plan = boom_planner.cli:main",
            "planner_node = boom_planner.nodes.planner_node:main",
            "boom_sim_node = boom_planner.nodes.boom_sim_node:main",
            "remote_controller = boom_planner.nodes.remote_controller:main",
            "boom-demo = boom_planner.nodes.demo:main",
            "boom-bag = boom_planner.bag.cli:main",
        ],
    },
)
