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

"""A remote's jog stream through the real nodes: ``python bench/jog_stream_bench.py``.

``planner_node`` and ``boom_sim_node`` (cylinders, time_scale 4, from a deployed pose) run as
processes; this process is the remote and streams a 20 Hz jog (boom_cylindrical, 0.15 m/s up,
then down, so the outlet stays where it was) for 6 s per stream, ``--count`` streams.
What an operator holding the lever feels is whether the boom keeps moving: measured are the
interruptions (the planner's log says "jog stopped" or "jog ended" while the stream runs: a
command or the joint states reached it late, and it braked), the gaps between the jog commands
the planner published (its 20 Hz tick as this process receives them over DDS: median, p99, max),
the remote's own gaps between its commands, and the planner's CPU share while streaming.  A tick
gap beyond ``jog.timeout`` (0.3 s) means a stream the operator held was dropped as stale.
Writes ``bench/jog_stream.md``.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from retarget_bench import arguments, start_boom  # noqa: E402  (sets the ROS environment)
from ros_probe import (Spinner, at_rest, jog_for, jog_interruptions, terminate,  # noqa: E402
                       wait_for)

JOG_RATE = 20.0
SPEED = 0.15


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process so far (s), from /proc."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def percentiles(values: list[float]) -> str:
    v = np.array(values) * 1000.0
    return f"{np.median(v):.0f} / {np.percentile(v, 99):.0f} / {np.max(v):.0f} ms"


def main() -> int:
    args = arguments(__doc__.splitlines()[0], "jog streams", HERE / "jog_stream.md")
    seconds = 6.0
    spinner = Spinner()
    probe = spinner.probe
    procs = start_boom("jog_stream", probe, "-p", "time_scale:=4.0")
    ticks, remote_gaps, interrupted, cpu, wall = [], [], 0, 0.0, 0.0
    try:
        for k in range(args.count):
            wait_for(lambda: at_rest(probe), 60, "the boom at rest")
            before = jog_interruptions(procs[0])
            commands = probe.count("/boom/joint_trajectory")
            cpu0 = cpu_seconds(procs[0].pid)
            velocity = (0.0, 0.0, SPEED if k % 2 == 0 else -SPEED)     # up, then down
            began, ended, gaps = jog_for(probe, seconds, velocity, frame="boom_cylindrical",
                                         rate=JOG_RATE)
            cpu += cpu_seconds(procs[0].pid) - cpu0
            wall += ended - began
            remote_gaps += gaps
            arrivals = [t for t, _ in probe.since("/boom/joint_trajectory", commands)
                        if began + 0.5 <= t <= ended]
            ticks += list(np.diff(arrivals))
            interrupted += jog_interruptions(procs[0]) > before
    finally:
        codes = terminate(*procs)
        spinner.close()
    over = sum(g > 0.3 for g in ticks)
    lines = [
        "# A jog stream through the real nodes",
        "",
        f"`python bench/jog_stream_bench.py --count {args.count}`; planner_node + boom_sim_node "
        f"(cylinders, time_scale 4), {args.count} streams of {seconds:g} s at "
        f"{JOG_RATE:g} Hz, {time.strftime('%Y-%m-%d')}, a 2-core machine.",
        "",
        "| what | value |",
        "|---|---|",
        f"| streams the planner interrupted (braked for a late command or joint state) | "
        f"{interrupted} / {args.count} |",
        f"| gaps between the planner's jog commands, median / p99 / max | "
        f"{percentiles(ticks)} |",
        f"| ... of them over jog.timeout (0.3 s) | {over} of {len(ticks)} |",
        f"| gaps between the remote's commands, median / p99 / max | "
        f"{percentiles(remote_gaps)} |",
        f"| planner CPU while streaming | {100.0 * cpu / wall:.0f} % of a core |",
        f"| node exit codes | {codes} |",
    ]
    args.out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if interrupted == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
