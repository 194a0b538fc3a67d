"""boom-demo: planner + simulated boom + remote, the paper's Section 6 goal, unattended.

Starts ``planner_node`` and ``boom_sim_node`` as separate processes with the same parameter file
(``--ros-args --params-file``; the sim with ``time_scale`` so the ~110 s unfolding from the
transport pose takes ~11 s), waits until the planner has joint states from the sim, drives the
outlet to (45.5, 0, 1.5) m with the remote controller's logic, prints where the outlet ended up,
then stops the nodes (SIGINT, wait, kill) and exits with the remote's code (0 reached, 1 refused,
3 failed or timeout; 2 bad arguments or a node that would not start).

::

    boom-demo [--params-file FILE] [--goal X Y Z] [--time-scale 10] [--timeout 150]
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

from boom_planner.ros.parameters import StartupError, default_params_file
from boom_planner.ros.processes import node_command, stop_process

from .remote_controller import EXIT_FAILED, EXIT_USAGE, RemoteController

PAPER_GOAL = (45.5, 0.0, 1.5)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="boom-demo", description=__doc__.splitlines()[0])
    parser.add_argument("--params-file", type=Path, default=None,
                        help="ROS 2 parameter file for both nodes (default config/boom_46m.yaml)")
    parser.add_argument("--goal", nargs=3, type=float, default=PAPER_GOAL,
                        metavar=("X", "Y", "Z"))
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
          f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')}")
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
        print(f"boom-demo: nodes ready after {time.monotonic() - began:.1f} s; goal "
              f"{list(args.goal)} (Jin & Wu 2013, Section 6)")
        outcome = remote.go(args.goal, timeout=args.timeout)
        print(f"boom-demo: {outcome.describe()}")
        code = outcome.code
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
