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

"""boom-demo: planner + simulated boom + remote, the paper's Section 6 goal, unattended.

Starts ``planner_node`` and ``boom_sim_node`` as separate processes with the same parameter file
(``--ros-args --params-file``; the sim with ``time_scale`` so the ~2 min unfolding from the
transport pose takes ~12 s), waits until the planner says it is ready, then drives the boom as an
operator does on a pour.  The three participants start within a second, so the demo and its nodes
announce themselves for 2 s (:mod:`boom_planner.ros.discovery_profile`) unless a Fast DDS profile
of the user's is set:

1. a first goal, ``--first`` (30, 10, 20) m, from the folded transport pose;
2. while the boom unfolds, after ``--retarget-after`` s, the paper's goal (45.5, 0, 1.5) m: the
   planner re-targets the moving boom (the new trajectory takes over from the old one's motion);
3. once the outlet is there, a short tip jog: 0.3 m/s up for 1.5 s (``boom_cylindrical``).

It prints what each step did and where the outlet ended up, then stops the nodes (SIGINT, wait,
kill) and exits with the remote's code (0 reached, 1 refused, 3 failed or timeout; 2 bad
arguments or a node that would not start).

::

    boom-demo [--params-file FILE] [--goal X Y Z] [--first X Y Z] [--retarget-after S]
              [--time-scale 10] [--timeout 150]
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Sequence

import rclpy

from boom_planner.ros import discovery_profile
from boom_planner.ros.parameters import StartupError, default_params_file
from boom_planner.ros.processes import node_command, stop_process

from .remote_controller import EXIT_FAILED, EXIT_USAGE, RemoteController

PAPER_GOAL = (45.5, 0.0, 1.5)
FIRST_GOAL = (30.0, 10.0, 20.0)
#: The demo's jog: radial, vertical (m/s) in boom_cylindrical, for this long (s).
JOG = ((0.0, 0.0, 0.3), 1.5)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="boom-demo", description=__doc__.splitlines()[0])
    parser.add_argument("--params-file", type=Path, default=None,
                        help="ROS 2 parameter file for both nodes (default config/boom_46m.yaml)")
    parser.add_argument("--goal", nargs=3, type=float, default=PAPER_GOAL,
                        metavar=("X", "Y", "Z"))
    parser.add_argument("--first", nargs=3, type=float, default=FIRST_GOAL,
                        metavar=("X", "Y", "Z"), help="the goal re-targeted from (m)")
    parser.add_argument("--retarget-after", type=float, default=3.0,
                        help="wall seconds of the first motion before the re-target (default 3)")
    parser.add_argument("--time-scale", type=float, default=10.0,
                        help="sim seconds per wall second (default 10)")
    parser.add_argument("--timeout", type=float, default=150.0,
                        help="wall seconds for the goal until settled (default 150)")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.time_scale) and 0.1 <= args.time_scale <= 100.0):
        print("boom-demo: error: --time-scale must be in [0.1, 100]", file=sys.stderr)
        return EXIT_USAGE
    try:
        params = args.params_file or default_params_file()
    except StartupError as exc:
        print(f"boom-demo: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if not params.is_file():
        print(f"boom-demo: error: no parameter file {params}", file=sys.stderr)
        return EXIT_USAGE

    began = time.monotonic()
    print(f"boom-demo: parameters {params}, sim time x{args.time_scale:g}, "
          f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')}; "
          f"{discovery_profile.apply(os.environ)}")
    processes = [
        subprocess.Popen(node_command("planner_node", params)),
        subprocess.Popen(node_command("boom_sim_node", params, "-p",
                                      f"time_scale:={float(args.time_scale)}")),
    ]
    rclpy.init()
    remote = RemoteController("boom_demo_remote")
    code = EXIT_FAILED
    try:
        deadline = time.monotonic() + 60.0
        missing = "starting"
        while missing and time.monotonic() < deadline:
            dead = [p for p in processes if p.poll() is not None]
            if dead:
                print(f"boom-demo: {Path(dead[0].args[0]).name} exited with "
                      f"{dead[0].returncode}", file=sys.stderr)
                return EXIT_USAGE
            missing = remote.wait_ready(timeout=0.5)
        if missing:
            print(f"boom-demo: nodes not ready after 60 s: {missing}", file=sys.stderr)
            return EXIT_FAILED
        print(f"boom-demo: nodes ready after {time.monotonic() - began:.1f} s; first goal "
              f"{list(args.first)}")
        first = remote.publish_goal(args.first)
        remote.spin_until(lambda: remote.status_of(first) is not None, 30.0)
        status = remote.status_of(first)
        print(f"boom-demo: first goal: {status.message if status else 'no status'}")
        remote.spin_for(args.retarget_after)
        print(f"boom-demo: re-target while moving to {list(args.goal)} "
              f"(Jin & Wu 2013, Section 6)")
        outcome = remote.go(args.goal, timeout=args.timeout)
        handover = outcome.status.get("handover", "?")
        print(f"boom-demo: {outcome.describe()} (planned from the boom {handover})")
        code = outcome.code
        if code == 0:
            (linear, seconds) = JOG
            jogged = remote.jog((linear[0], 0.0, linear[2]), (0.0, 0.0, 0.0),
                                "boom_cylindrical", seconds)
            print(f"boom-demo: tip jog {linear[2]:g} m/s up for {seconds:g} s: "
                  f"{jogged.describe()}")
            code = jogged.code
    except KeyboardInterrupt:
        code = EXIT_FAILED
    finally:
        remote.destroy_node()
        rclpy.try_shutdown()
        for process in processes:
            stop_process(process)
        print(f"boom-demo: done in {time.monotonic() - began:.1f} s, exit {code}")
    return code


if __name__ == "__main__":
    sys.exit(main())
