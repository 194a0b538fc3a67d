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

"""Compute time of one tip-jog step (issue 15, section 2): ``python bench/jog_bench.py``.

Target: one jog step (command -> joint command) <= 2 ms median / 5 ms p95 on this machine, with
the 46 m boom (``config/boom_46m.yaml``), in free space and in obstacle scenes.

Each case first runs the jog to record the states a real jog passes through (from rest through
the acceleration ramp, cruising, and for the obstacle cases the slowdown and the stop at the
clearance, where the braking-path check works hardest), then times
:meth:`JogController.step` on every recorded state, in ``--passes`` separate passes over the
case (seconds apart, so one slow spell of this shared 2-core machine does not hold all of them).
Also timed per state: :meth:`JogController.horizon` with :data:`PUBLISHED_STEPS` steps and the
braking tail, plus the cylinder commands of that trajectory
(:meth:`HydraulicsModel.cylinder_trajectory`): the core's whole share of what ``planner_node``
publishes per jog tick (message building excluded).

Reported: wall-clock median and p95 of each state's fastest pass (what the target is judged on,
as ``bench/run.py`` keeps the faster of two runs of a plan), the same over all timed calls, the
per-pass medians and p95s (the spread the machine's load gives), the thread CPU time's median
and p95 (what the step itself costs, without the time other processes held the core), and the
load average.  Writes ``bench/jog.md``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from boom_planner.collision import CollisionModel  # noqa: E402
from boom_planner.config import load_config  # noqa: E402
from boom_planner.jog import JogController  # noqa: E402
from boom_planner.jog_command import jog_command  # noqa: E402
from boom_planner.scene import Scene, load_scene  # noqa: E402

#: Targets of issue 15 (ms).
TARGET_MEDIAN, TARGET_P95 = 2.0, 5.0
#: Control period of the recorded jogs (s): 20 Hz, inside the 10-50 Hz of the issue.
PERIOD = 0.05
#: Steps of a published horizon (``planner_node``'s ``JOG_STEPS``).
PUBLISHED_STEPS = 3


@dataclass(frozen=True)
class Case:
    """One timed jog: a scene (or free space) and the boom poses it starts from."""

    name: str
    scene: str | None          # config/scenes/<scene>.yaml, or free space
    elevations_deg: tuple[float, ...]
    slew_deg: float
    frame: str
    linear: tuple[float, float, float]
    angular: tuple[float, float, float]
    seconds: float


CASES = (
    Case("free space, boom_base (0.3, 0.1, 0.2) m/s", None, (60, 20, -10, -30, -60), 0.0,
         "boom_base", (0.3, 0.1, 0.2), (0, 0, 0), 15.0),
    Case("free space, boom_cylindrical out 0.2 m/s + slew 0.01 rad/s", None,
         (60, 20, -10, -30, -60), -30.0, "boom_cylindrical", (0.2, 0, 0), (0, 0, 0.01), 15.0),
    Case("building: at the face, 0.4 m/s", "building", (83, 62, 50, -55, -88), 0.0,
         "boom_base", (0.4, 0, 0), (0, 0, 0), 60.0),
    Case("building: down onto the roof, 0.4 m/s", "building", (74, 54, 29, 22, -60), 0.0,
         "boom_base", (0, 0, -0.4), (0, 0, 0), 60.0),
    Case("building: slewing into its side, 0.02 rad/s", "building", (30, 10, 0, -10, -20), 90.0,
         "boom_cylindrical", (0, 0, 0), (0, 0, -0.02), 60.0),
    Case("power line: slewing into the 20 kV line, 0.02 rad/s", "power_line",
         (58, 35, 29, 11, -25), 90.0, "boom_cylindrical", (0, 0, 0), (0, 0, -0.02), 60.0),
)


def pose(elevations_deg: tuple[float, ...], slew_deg: float) -> np.ndarray:
    phi = np.deg2rad(elevations_deg)
    return np.concatenate(([math.radians(slew_deg), phi[0]], np.pi + np.diff(phi)))


def record(controller: JogController, case: Case) -> tuple[list, object, list[str]]:
    """The states of the jog (up to ``case.seconds``, or 1 s after it came to rest) and the
    kind of each step's reason (a clearance's distance left out)."""
    command = jog_command(case.frame, case.linear, case.angular)
    q, qd = pose(case.elevations_deg, case.slew_deg), np.zeros(6)
    states, reasons, resting = [], [], 0
    for _ in range(int(case.seconds / PERIOD)):
        states.append((q, qd))
        step = controller.step(q, qd, command, PERIOD)
        reasons.append(re.sub(r" -?[0-9.]+ m$", "", step.reason) or "full command")
        q, qd = step.q, step.qd
        resting = resting + 1 if step.halted and not qd.any() else 0
        if resting * PERIOD >= 1.0:
            break
    return states, command, reasons


def time_calls(call, states, passes: int) -> tuple[np.ndarray, np.ndarray]:
    """Wall and thread-CPU times (ms), ``(passes, len(states))`` each."""
    wall = np.empty((passes, len(states)))
    cpu = np.empty_like(wall)
    for p in range(passes):
        if p:
            time.sleep(1.0)
        for i, (q, qd) in enumerate(states):
            w, c = time.perf_counter(), time.thread_time()
            call(q, qd)
            cpu[p, i] = (time.thread_time() - c) * 1e3
            wall[p, i] = (time.perf_counter() - w) * 1e3
    return wall, cpu


def summary(wall: np.ndarray, cpu: np.ndarray) -> dict[str, float | list[float]]:
    fastest = wall.min(axis=0)
    return {"fastest_median": float(np.median(fastest)),
            "fastest_p95": float(np.percentile(fastest, 95)),
            "median": float(np.median(wall)), "p95": float(np.percentile(wall, 95)),
            "max": float(wall.max()),
            "pass_medians": [float(np.median(row)) for row in wall],
            "pass_p95s": [float(np.percentile(row, 95)) for row in wall],
            "cpu_median": float(np.median(cpu)), "cpu_p95": float(np.percentile(cpu, 95))}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--passes", type=int, default=5, help="timed passes per case")
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "jog.md")
    args = parser.parse_args(argv)
    config = load_config(ROOT / "config" / "boom_46m.yaml")
    load_before = os.getloadavg()
    rows = []
    for case in CASES:
        scene = Scene() if case.scene is None else load_scene(
            ROOT / "config" / "scenes" / f"{case.scene}.yaml",
            config.collision.default_clearance, config.collision.power_line_rule)
        controller = JogController(config, CollisionModel(config.boom, scene, config.collision))
        states, command, reasons = record(controller, case)
        step = summary(*time_calls(lambda q, qd: controller.step(q, qd, command, PERIOD),
                                   states, args.passes))

        def publish(q: np.ndarray, qd: np.ndarray) -> None:
            trajectory = controller.horizon(q, qd, command, PERIOD, PUBLISHED_STEPS).trajectory
            config.hydraulics.cylinder_trajectory(trajectory.t, trajectory.q, trajectory.qd)

        horizon = summary(*time_calls(publish, states, max(1, args.passes // 2)))
        counts = {r: reasons.count(r) for r in dict.fromkeys(reasons)}
        rows.append((case, len(states), step, horizon, counts))
        print(f"{case.name}: step (fastest pass) {step['fastest_median']:.3f} / "
              f"{step['fastest_p95']:.3f} ms, all calls {step['median']:.3f} / "
              f"{step['p95']:.3f} ms, CPU {step['cpu_median']:.3f} / {step['cpu_p95']:.3f} ms; "
              f"publish {horizon['fastest_median']:.3f} / {horizon['fastest_p95']:.3f} ms",
              flush=True)
    load_after = os.getloadavg()
    args.out.write_text(report(rows, args.passes, load_before, load_after))
    print(f"wrote {args.out}")
    return 0 if all(meets(row[2]) for row in rows) else 1


def meets(step: dict) -> bool:
    """The issue's target, on each state's fastest pass."""
    return step["fastest_median"] <= TARGET_MEDIAN and step["fastest_p95"] <= TARGET_P95


def report(rows: list, passes: int, load_before: tuple, load_after: tuple) -> str:
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                                capture_output=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    lines = [
        "# Tip jog: compute time of one step",
        "",
        f"Generated by `python bench/jog_bench.py` on "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, commit `{commit}`.",
        "",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"{platform.platform()}; Python {platform.python_version()}, numpy {np.__version__}. "
        f"Load average (1/5/15 min) {'/'.join(f'{v:.2f}' for v in load_before)} before, "
        f"{'/'.join(f'{v:.2f}' for v in load_after)} after: the machine is shared, times are "
        f"wall-clock, every state timed in {passes} passes a second apart; the target is judged "
        f"on each state's fastest pass (as `bench/run.py` keeps the faster run of a plan), all "
        f"calls and the thread CPU time beside it.",
        "",
        "The 46 m boom (`config/boom_46m.yaml`), control period "
        f"{PERIOD * 1e3:.0f} ms; each case's states are those of a real jog from rest (ramp, "
        "cruise, and in the obstacle scenes the slowdown and the stop at the clearance). "
        "`step` is `JogController.step` (command -> next joint state); `publish` is "
        f"`horizon(n={PUBLISHED_STEPS})` ({PUBLISHED_STEPS} steps and the braking tail, as "
        "`planner_node` streams each tick) plus its cylinder commands, the core's share of a "
        "published command.  CPU = thread CPU time (what the step costs without the time "
        "other processes held the core).",
        "",
        f"Target (issue 15): step median <= {TARGET_MEDIAN:g} ms, p95 <= {TARGET_P95:g} ms.",
        "",
        "| case | states | step, fastest pass: median / p95 (ms) | step, all calls: median / "
        "p95 / max (ms) | per-pass medians (ms) | per-pass p95 (ms) | step CPU median / p95 "
        "(ms) | publish, fastest pass: median / p95 (ms) | met | reasons (steps) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for case, n, step, horizon, counts in rows:
        reasons = ", ".join(f"{r} {c}" for r, c in counts.items())
        lines.append(
            f"| {case.name} | {n} | {step['fastest_median']:.3f} / {step['fastest_p95']:.3f} | "
            f"{step['median']:.3f} / {step['p95']:.3f} / {step['max']:.2f} | "
            f"{', '.join(f'{m:.3f}' for m in step['pass_medians'])} | "
            f"{', '.join(f'{m:.2f}' for m in step['pass_p95s'])} | {step['cpu_median']:.3f} / "
            f"{step['cpu_p95']:.3f} | {horizon['fastest_median']:.3f} / "
            f"{horizon['fastest_p95']:.3f} | {'met' if meets(step) else 'NOT met'} | "
            f"{reasons} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
