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

"""The e-stop with the real nodes: ``python bench/estop_bench.py [--count 20] [--seed 1]`` writes
``bench/estop.md``.

``planner_node`` and ``boom_sim_node`` (cylinder mode, ``time_scale`` 1: wall time is the boom's
time) run as processes on a ROS domain of their own.  Each trial sends a random reachable goal
(:func:`retarget_bench.random_goals`), waits until its trajectory has run a random 1.5-4 s, then
publishes ``boom/stop`` and records, from the moment of publishing:

* the sim's ``aborted`` (reason ``stop``) execution event and the first latched
  ``boom/stopped`` true (the planner's or the sim's, whichever comes first), by arrival;
* the first joint state stamped after the stop whose joint speeds are all below 0.01 deg/s
  (the valves closed: the boom at rest), by its stamp;
* how far the outlet travelled from where it was at the stop to that rest.

Then ``boom/resume`` and the next trial from where the boom stopped.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from std_msgs.msg import Empty

from retarget_bench import HERE, arguments, random_goals, start_boom
from boom_planner.kinematics import outlet
from ros_probe import CONFIG, Spinner, positions, terminate, values, wait_for

AT_REST = math.radians(0.01)


def stamp_of(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def trial(probe, goal: np.ndarray, moving_for: float) -> dict | None:
    """One goal, stopped ``moving_for`` s into its motion; None when it was not planned."""
    status = probe.status(probe.goal(goal), timeout=60)
    if status.level != DiagnosticStatus.OK:
        return None
    stamp = values(status)["trajectory_stamp"]
    probe.execution(stamp, "started", timeout=20)
    time.sleep(moving_for)
    events0, stopped0 = probe.count("/boom/execution"), probe.count("/boom/stopped")
    states0 = probe.count("/joint_states")
    states_of_planner0 = probe.count("/boom/planner_state")
    sent_wall = time.monotonic()
    sent_ros = probe.get_clock().now().nanoseconds * 1e-9
    probe.pubs["/boom/stop"].publish(Empty())

    def aborted():
        for t, e in probe.since("/boom/execution", events0):
            v = values(e)
            if v.get("event") == "aborted" and v.get("reason") == "stop":
                return t
        return None

    def at_rest():
        for _, m in probe.since("/joint_states", states0):
            if stamp_of(m) > sent_ros and np.max(np.abs(m.velocity)) < AT_REST:
                return m
        return None

    abort_at = wait_for(aborted, 10, "the sim's stop abort")
    stopped_at = wait_for(lambda: next((t for t, m in probe.since("/boom/stopped", stopped0)
                                        if m.data), None), 10, "boom/stopped true")
    rest = wait_for(at_rest, 10, "the boom at rest")
    before = [m for _, m in probe.since("/joint_states", max(0, states0 - 50))
              if stamp_of(m) <= sent_ros]
    at_stop = outlet(CONFIG.boom, positions(before[-1]))
    speed = float(np.linalg.norm(np.asarray(before[-1].velocity)))
    row = {"abort_ms": (abort_at - sent_wall) * 1e3, "stopped_ms": (stopped_at - sent_wall) * 1e3,
           "rest_ms": (stamp_of(rest) - sent_ros) * 1e3,
           "travel_mm": float(np.linalg.norm(outlet(CONFIG.boom, positions(rest)) - at_stop))
           * 1e3, "joint_speed_deg_s": math.degrees(speed)}
    wait_for(lambda: state_since(probe, states_of_planner0) == "stopped", 10,
             "the planner stopped")
    resumed0 = probe.count("/boom/planner_state")
    probe.pubs["/boom/resume"].publish(Empty())
    wait_for(lambda: state_since(probe, resumed0) == "ready", 30, "the planner resumed")
    return row


def state_since(probe, index: int) -> str:
    """The planner's newest latched state published since ``index``, or ''."""
    states = probe.since("/boom/planner_state", index)
    return values(states[-1][1]).get("state", "") if states else ""


def main() -> int:
    args = arguments(__doc__.splitlines()[0], "stops", HERE / "estop.md")
    rng = np.random.default_rng(args.seed)
    goals = random_goals(args.count, rng)
    spinner = Spinner()
    probe = spinner.probe
    procs = start_boom("estop", probe)
    rows, unplanned = [], 0
    try:
        for goal in goals:
            row = trial(probe, goal, float(rng.uniform(1.5, 4.0)))
            if row is None:
                unplanned += 1
            else:
                rows.append(row)
    finally:
        terminate(*procs)
        spinner.close()

    def stat(key: str) -> str:
        a = np.array([r[key] for r in rows])
        return f"{np.median(a):.1f} / {np.percentile(a, 95):.1f} / {a.max():.1f}"

    lines = [
        "# E-stop with the real nodes",
        "",
        f"`python bench/estop_bench.py --count {args.count} --seed {args.seed}`; planner_node + "
        f"boom_sim_node (cylinders, time_scale 1), {time.strftime('%Y-%m-%d')}, a 2-core "
        f"machine shared with other work.  {len(rows)} stops of a moving boom "
        f"({unplanned} goals not planned).  From publishing `boom/stop`:",
        "",
        "| what | median / p95 / max |",
        "|---|---|",
        f"| the sim's `aborted` (stop) event received (ms) | {stat('abort_ms')} |",
        f"| the first `boom/stopped` true received (planner or sim) (ms) | {stat('stopped_ms')} |",
        f"| first joint state at rest (< 0.01 deg/s every joint), by its stamp (ms) | "
        f"{stat('rest_ms')} |",
        f"| outlet travel from the stop to rest (mm) | {stat('travel_mm')} |",
        f"| joint speed at the stop (deg/s, norm) | {stat('joint_speed_deg_s')} |",
    ]
    args.out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if rows else 1


if __name__ == "__main__":
    sys.exit(main())
