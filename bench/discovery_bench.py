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

"""How long until a remote started with the nodes can drive them, with and without the shipped
Fast DDS discovery profile: ``python bench/discovery_bench.py [--runs 10]`` writes
``bench/discovery.md``.

Each run is what ``boom-demo`` does: a process creates a remote (``RemoteController``), then
starts ``planner_node`` and ``boom_sim_node``, and waits until the remote says they are ready
(:meth:`RemoteController.wait_ready`: the planner's latched state, its goal subscription, the
sim's outlet and every answer topic matched).  Runs alternate between Fast DDS's defaults and
``config/fastdds_discovery.xml`` (:mod:`boom_planner.ros.discovery_profile`), over Fast DDS's
builtin transports and over UDPv4 alone, each on a ROS domain of its own, so all four see the
same machine.
"""

from __future__ import annotations

import argparse
import os
import random
import subprocess
import sys
import time
from pathlib import Path

from boom_planner.config import default_config_path
from boom_planner.ros.discovery_profile import PROFILE_NAME, PROFILE_VARIABLES

HERE = Path(__file__).resolve().parent


def one_run() -> None:
    """In a fresh process: remote first, then the two nodes; print the seconds until ready."""
    import rclpy

    from boom_planner.nodes.remote_controller import RemoteController
    from boom_planner.ros.parameters import default_params_file
    from boom_planner.ros.processes import node_command, stop_process

    params = default_params_file()
    rclpy.init()
    remote = RemoteController("discovery_bench_remote")
    began = time.monotonic()
    nodes = [subprocess.Popen(node_command(name, params), stderr=subprocess.DEVNULL)
             for name in ("planner_node", "boom_sim_node")]
    missing = remote.wait_ready(timeout=20.0)
    ready = time.monotonic() - began
    remote.destroy_node()
    rclpy.try_shutdown()
    for node in nodes:
        stop_process(node)
    print(f"{ready:.3f}" if not missing else f"not ready: {missing}")


def _label(variant: tuple[str, Path | None]) -> str:
    transports, profile = variant
    return (f"{'UDPv4 only' if transports else 'UDPv4 + shared memory'}, "
            f"{profile.name if profile else 'Fast DDS defaults'}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10, help="runs per variant (default 10)")
    parser.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        one_run()
        return 0
    profile = default_config_path(PROFILE_NAME)
    # (transports, profile file or None): Fast DDS's builtin transports (UDPv4 and shared
    # memory), and UDPv4 alone as the README advises for a truck where a node may be killed.
    variants = [(transports, chosen) for transports in ("", "UDPv4")
                for chosen in (None, profile)]
    domains = random.Random(os.getpid()).sample(range(101, 201), len(variants) * args.runs)
    times: dict[tuple, list[float]] = {variant: [] for variant in variants}
    failures: dict[tuple, int] = {variant: 0 for variant in variants}
    scripts = str(Path(sys.executable).parent)
    for run, domain in enumerate(domains):
        variant = variants[run % len(variants)]
        env = {key: value for key, value in os.environ.items()
               if key not in (*PROFILE_VARIABLES, "FASTDDS_BUILTIN_TRANSPORTS")}
        env.update(ROS_DOMAIN_ID=str(domain), PATH=scripts + os.pathsep + env.get("PATH", ""))
        if variant[0]:
            env["FASTDDS_BUILTIN_TRANSPORTS"] = variant[0]
        if variant[1] is not None:
            env[PROFILE_VARIABLES[0]] = str(variant[1])
        out = subprocess.run([sys.executable, __file__, "--one"], env=env, text=True,
                             capture_output=True, timeout=60).stdout.strip().splitlines()
        line = out[-1] if out else "no output"
        print(f"{_label(variant)}: {line}", flush=True)
        try:
            times[variant].append(float(line))
        except ValueError:
            failures[variant] += 1
    lines = ["# Nodes ready for a remote started with them (`bench/discovery_bench.py`)", "",
             f"{args.runs} runs per row, interleaved, each on a ROS domain of its own "
             f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}).", "",
             "| Fast DDS participants | ready after (s), each run | median | slowest | over 2 s |",
             "|---|---|---|---|---|"]
    for variant, values in times.items():
        ordered = sorted(values)
        median = ordered[len(ordered) // 2] if ordered else float("nan")
        slowest = ordered[-1] if ordered else float("nan")
        over = sum(value > 2.0 for value in values) + failures[variant]
        lines.append(f"| {_label(variant)} | {' '.join(f'{v:.2f}' for v in values)} | "
                     f"{median:.2f} | {slowest:.2f} | {over} of {args.runs} |")
    (HERE / "discovery.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
