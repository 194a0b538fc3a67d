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

"""CPU of an idle boom_sim_node (no trajectory), share of one core, with and without subscribers.

    .venv/bin/python bench/sim_idle_cpu.py [--seconds 5] [--repeat 3] [--time-scale 10]
                                           [--node "CMD ..."]

Starts the node (default: the installed ``boom_sim_node``; ``--node`` runs another command, e.g.
an older version of the module with ``python old_boom_sim_node.py``) on a private ROS domain,
waits for its joint states, then reads its user + system CPU time from ``/proc`` over
``--seconds`` windows: first with no subscriber, then with one reliable subscriber per state topic
(as the planner has).  Prints one line per window and the median and spread of each case.
"""

from __future__ import annotations

import argparse
import os
import random
import shlex
import signal
import statistics
import subprocess
import threading
import time


def cpu_seconds(pid: int) -> float:
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def windows(pid: int, seconds: float, repeat: int) -> list[float]:
    shares = []
    for _ in range(repeat):
        c0, t0 = cpu_seconds(pid), time.monotonic()
        time.sleep(seconds)
        shares.append((cpu_seconds(pid) - c0) / (time.monotonic() - t0))
    return shares


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--time-scale", type=float, default=10.0)
    parser.add_argument("--node", default="boom_sim_node")
    args = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(101, 200)))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

    import rclpy
    from geometry_msgs.msg import PointStamped
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    proc = subprocess.Popen(shlex.split(args.node) + [
        "--ros-args", "-p", f"time_scale:={args.time_scale}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    node = rclpy.create_node("sim_idle_cpu")
    received = []
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    try:
        probe = node.create_subscription(JointState, "joint_states", received.append, 10)
        thread.start()
        end = time.monotonic() + 30
        while not received:
            assert time.monotonic() < end, "no joint states"
            time.sleep(0.05)
        node.destroy_subscription(probe)
        time.sleep(1.0)
        alone = windows(proc.pid, args.seconds, args.repeat)
        for topic, kind in (("joint_states", JointState), ("boom/outlet", PointStamped),
                            ("boom/cylinder_states", JointState)):
            node.create_subscription(kind, topic, lambda m: None, 10)
        time.sleep(1.0)
        heard = windows(proc.pid, args.seconds, args.repeat)
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=10)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    for name, shares in (("no subscriber", alone), ("3 subscribers", heard)):
        print(f"{args.node} time_scale {args.time_scale:g}, {name}: "
              f"median {100 * statistics.median(shares):.1f} % of a core "
              f"(windows: {', '.join(f'{100 * s:.1f}' for s in shares)} %)")


if __name__ == "__main__":
    main()
