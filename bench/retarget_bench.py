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

"""Re-targeting a moving boom with the real nodes (issue 15, section 1): ``python
bench/retarget_bench.py [--count 20] [--seed 1]`` writes ``bench/retarget.md``.

``planner_node`` and ``boom_sim_node`` (cylinder mode, ``time_scale`` 4, from a deployed pose)
run as processes on a ROS domain of their own.  A chain of random reachable goals (the outlets of
random in-limit configurations clear of the ground and of crossing arms) is sent, each one at a
random moment (10-80 % of its first 6 s of wall time) of the motion to the one before, so that
every goal after
the first is a re-target of a moving boom.  Per re-target it records whether it was accepted
(plan status OK, planned from the moving boom), the goal-to-trajectory latency (the planner's
``latency_s``), the largest position and velocity jump between the old trajectory's reference at
the switch and the new trajectory's first point; at the end the outlet's error at the last goal
(sim, no droop).
"""

from __future__ import annotations

import argparse
import math
import os
import random
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "test"))
os.environ.setdefault("ROS_DOMAIN_ID", str(random.Random(os.getpid()).randint(101, 200)))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ["PATH"] = str(Path(sys.executable).parent) + os.pathsep + os.environ["PATH"]

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402

from boom_planner.kinematics import outlet  # noqa: E402
from boom_planner.planner import Planner  # noqa: E402
from boom_planner.workspace import with_ground  # noqa: E402
from boom_planner.scene import Scene  # noqa: E402
from ros_probe import (CONFIG, Spinner, reference, seconds, start, terminate,  # noqa: E402
                       values, wait_for)

TIME_SCALE = 4.0
POSE_DEG = [0.0, 60.0, 150.0, 170.0, 180.0, 180.0]


def random_goals(count: int, rng: np.random.Generator) -> list[np.ndarray]:
    """Outlets of random configurations that the planner accepts as goals (above the ground,
    outside every clearance), at least 8 m apart in a row so that each is a real motion."""
    boom = CONFIG.boom
    planner = Planner(CONFIG, with_ground(Scene(), boom, CONFIG.collision.default_clearance))
    goals: list[np.ndarray] = []
    while len(goals) < count:
        q = rng.uniform(boom.joint_min, boom.joint_max)
        q[0] = rng.uniform(-math.pi, math.pi)
        q[1] = rng.uniform(math.radians(10.0), math.radians(80.0))
        goal = outlet(boom, q)
        try:
            planner.check_goal(goal)
        except ValueError:
            continue
        if goals and np.linalg.norm(goal - goals[-1]) < 8.0:
            continue
        goals.append(goal)
    return goals


def arguments(description: str, trials: str, out: Path) -> argparse.Namespace:
    """The live benches' command line: ``--count`` trials (default 20), ``--seed``, ``--out``."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--count", type=int, default=20, help=f"{trials} (default 20)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=out)
    return parser.parse_args()


def start_boom(name: str, probe, *sim_parameters: str) -> list:
    """``planner_node`` and ``boom_sim_node`` (from :data:`POSE_DEG`, with ``sim_parameters``),
    named ``bench_<name>_planner`` / ``_sim``, once ``probe`` hears the planner ready and the
    sim's outlet; the processes, for :func:`ros_probe.terminate`."""
    procs = [start("planner_node", name=f"bench_{name}_planner"),
             start("boom_sim_node", "--ros-args", *sim_parameters,
                   "-p", f"initial_pose_deg:={POSE_DEG}", name=f"bench_{name}_sim")]
    try:
        probe.ready(60)
        wait_for(lambda: probe.count("/boom/outlet"), 20, "the sim")
    except BaseException:
        terminate(*procs)
        raise
    return procs


def main() -> int:
    args = arguments(__doc__.splitlines()[0], "re-targets", HERE / "retarget.md")
    rng = np.random.default_rng(args.seed)
    goals = random_goals(args.count + 1, rng)
    spinner = Spinner()
    probe = spinner.probe
    procs = start_boom("retarget", probe, "-p", f"time_scale:={TIME_SCALE}")
    rows = []
    try:
        plans = []
        for k, goal in enumerate(goals):
            status = probe.status(probe.goal(goal), timeout=60)
            v = values(status)
            plans.append((status, v))
            if status.level == DiagnosticStatus.OK:
                probe.execution(v["trajectory_stamp"], "started", timeout=20)
            if k < len(goals) - 1:      # a random moment of the motion just planned
                wall = float(v.get("duration_s", "4")) / TIME_SCALE
                time.sleep(rng.uniform(0.1, 0.8) * min(wall, 6.0))
        for (old, ov), (new, nv) in zip(plans, plans[1:]):
            accepted = new.level == DiagnosticStatus.OK
            moving = accepted and nv.get("handover") == "moving"
            events = [values(e)["event"] for _, e in probe.since("/boom/execution")
                      if values(e).get("trajectory_stamp") == ov.get("trajectory_stamp")]
            row = {"accepted": accepted, "moving": moving,
                   "latency": float(nv.get("latency_s", "nan")),
                   "message": f"{new.message} (handover {nv.get('handover')}, the trajectory "
                              f"before it: {', '.join(events) or 'no execution events'})"}
            if moving and old.level == DiagnosticStatus.OK:
                started = values(probe.execution(ov["trajectory_stamp"], "started"))
                tau = (seconds(nv["trajectory_stamp"]) - seconds(started["starts_at"])) * \
                    float(started["time_scale"])
                q_old, v_old = reference(probe.trajectory(ov["trajectory_stamp"]), tau)
                first = probe.trajectory(nv["trajectory_stamp"]).points[0]
                row["jump_deg"] = float(np.max(np.rad2deg(np.abs(
                    np.asarray(first.positions) - q_old))))
                limit = CONFIG.trajectory.max_acceleration * CONFIG.trajectory.sample_period
                row["velocity_share"] = float(np.max(np.abs(
                    np.asarray(first.velocities) - v_old) / limit))
            rows.append(row)
        last = plans[-1][1]
        done = values(probe.execution(last["trajectory_stamp"], "finished", timeout=240))
        final = np.array([float(x) for x in done["outlet"].split()])
        final_error = float(np.linalg.norm(final - goals[-1]))
    finally:
        terminate(*procs)
        spinner.close()
    accepted = [r for r in rows if r["accepted"]]
    latency = np.array([r["latency"] for r in accepted]) * 1000.0
    jumps = [r["jump_deg"] for r in accepted if "jump_deg" in r]
    shares = [r["velocity_share"] for r in accepted if "velocity_share" in r]
    lines = [
        "# Re-targeting a moving boom (real nodes)",
        "",
        f"`python bench/retarget_bench.py --count {args.count} --seed {args.seed}`; "
        f"planner_node + boom_sim_node (cylinders, time_scale {TIME_SCALE:g}), "
        f"{time.strftime('%Y-%m-%d')}, a 2-core machine shared with other work.",
        "",
        "| what | value | target |",
        "|---|---|---|",
        f"| re-targets accepted | {len(accepted)} / {len(rows)} | {len(rows)} / {len(rows)} |",
        f"| ... of them planned from the moving boom (the others found it at rest: its motion "
        f"had ended, or it was braked because planning could not keep up) | "
        f"{sum(r['moving'] for r in rows)} | |",
        f"| goal to new trajectory, median / p95 | {np.median(latency):.0f} / "
        f"{np.percentile(latency, 95):.0f} ms | (benchmark) |",
        f"| largest position jump at the switch | {max(jumps):.4f} deg | <= 0.5 deg |",
        f"| largest velocity jump / (max acceleration x sample period) | {max(shares):.3f} |"
        f" <= 1 |",
        f"| outlet at the last goal (sim, no droop) | {final_error * 100:.2f} cm | <= 5 cm |",
        "",
        "Refused: " + ("none" if len(accepted) == len(rows) else
                       "; ".join(r["message"] for r in rows if not r["accepted"])) + ".",
        "Planned from rest: " + ("none" if all(r["moving"] for r in rows) else
                                 "; ".join(r["message"] for r in rows
                                           if r["accepted"] and not r["moving"])) + ".",
    ]
    args.out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if len(accepted) == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
