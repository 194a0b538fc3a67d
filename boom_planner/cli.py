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

"""``boom-plan``: plan outlet goals from the command line (also ``python -m boom_planner``).

::

    boom-plan --config CONFIG.yaml [--obstacles SCENE.yaml] --start D D D D D D --goal X Y Z
              [--seed N] [--algorithm improved|standard] [--profile NAME] [--json]
              [--plot OUT.png] [--convergence OUT.png [--convergence-seeds N]] [--cylinders]
    boom-plan --config CONFIG.yaml [--obstacles SCENE.yaml] --batch GOALS.csv [--seed N]
              --json-lines

Start angles in degrees, goals in metres in ``boom_base`` (z up).  ``GOALS.csv`` has the header
``s0,...,s{n-1},gx,gy,gz``, one start angle per joint of the configured boom
(``s0,s1,s2,s3,s4,s5,gx,gy,gz`` for a five-arm boom).  Exit 0 when the run worked, even if
some goals failed (each says why); exit 2 with one line naming the bad argument or config key.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np

from .config import ConfigError, PlannerConfig, default_config_path, load_config
from .planner import Planner, PlanResult
from .scene import Scene, load_scene

#: The goal columns of a batch CSV, after one start column per joint (:func:`batch_header`).
GOAL_COLUMNS = ("gx", "gy", "gz")


def batch_header(n_joints: int) -> tuple[str, ...]:
    """The header a batch CSV for a boom of ``n_joints`` joints starts with."""
    return tuple(f"s{k}" for k in range(n_joints)) + GOAL_COLUMNS


class UsageError(Exception):
    """A bad argument: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, not argparse's usage block
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="boom-plan", description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", type=Path, default=None,
                        help="ROS 2 parameter file (default: the shipped config/boom_46m.yaml)")
    parser.add_argument("--obstacles", type=Path, help="scene YAML with an 'obstacles' list")
    parser.add_argument("--start", type=float, nargs="+", metavar="DEG",
                        help="start joint angles in degrees (default: the transport pose)")
    parser.add_argument("--goal", type=float, nargs=3, metavar=("X", "Y", "Z"),
                        help="outlet goal in metres, boom_base frame")
    parser.add_argument("--batch", type=Path, help="CSV of starts and goals")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--algorithm", choices=("improved", "standard"))
    parser.add_argument("--profile", help="weight profile: energy, tilt or balanced")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--json-lines", action="store_true", help="one JSON object per goal")
    parser.add_argument("--plot", type=Path, help="draw the boom (Figs. 4-7) to this PNG")
    parser.add_argument("--convergence", type=Path,
                        help="draw best fitness against iteration (Fig. 8: improved and "
                        "standard PSO from the same uniform swarms, median and inter-quartile "
                        "band over seeds, as bench/fig8.md) to this PNG")
    parser.add_argument("--convergence-seeds", type=int, default=30, metavar="N",
                        help="paired seeds of --convergence (default 30)")
    parser.add_argument("--cylinders", action="store_true",
                        help="add the cylinder trajectory (stroke, rod speed, valve current)")
    return parser


def load_setup(args: argparse.Namespace) -> tuple[PlannerConfig, Scene]:
    config = load_config(args.config or default_config_path())
    if args.profile is not None:
        config = config.with_profile(args.profile)
    if args.algorithm is not None:
        config = config.with_algorithm(args.algorithm)
    scene = Scene()
    if args.obstacles is not None:
        scene = load_scene(args.obstacles, config.collision.default_clearance,
                           config.collision.power_line_rule)
    return config, scene


def parse_start(values: Sequence[float] | None, config: PlannerConfig, name: str) -> np.ndarray:
    """Degrees -> radians, checked against the joint count and limits."""
    boom = config.boom
    if values is None:
        return boom.transport_pose.copy()
    if len(values) != boom.n_joints:
        raise UsageError(f"{name} needs {boom.n_joints} joint angles, got {len(values)}")
    start = np.deg2rad(np.asarray(values, dtype=float))
    if not np.all(np.isfinite(start)):
        raise UsageError(f"{name} has a non-finite angle")
    return start


def batch_rows(path: Path, n_joints: int) -> Iterator[tuple[int, list[str]]]:
    """Rows of a goals CSV after its header (which must be :func:`batch_header`)."""
    try:
        handle = path.open(newline="")
    except OSError as exc:
        raise UsageError(f"--batch: cannot read {path}: {exc.strerror}") from None
    with handle:
        reader = csv.reader(handle)
        header = next(reader, None)
        expected = batch_header(n_joints)
        if header is None or tuple(h.strip() for h in header) != expected:
            raise UsageError(f"--batch: {path} must start with the header "
                             f"{','.join(expected)}")
        for number, row in enumerate(reader, start=2):
            if row and any(cell.strip() for cell in row):
                yield number, row


def plan_row(planner: Planner, number: int, row: list[str], seed: int) -> dict[str, Any]:
    """Plan one CSV row; a malformed row is a failed goal, not a failed run."""
    n = planner.boom.n_joints
    try:
        if len(row) != n + len(GOAL_COLUMNS):
            raise ValueError(f"expected {n + len(GOAL_COLUMNS)} values, got {len(row)}")
        values = [float(cell) for cell in row]
    except ValueError as exc:
        return {"success": False, "row": number, "message": f"row {number}: {exc}"}
    start, goal = np.deg2rad(values[:n]), np.asarray(values[n:])
    try:
        result = planner.plan(start, goal, seed=seed)
    except ValueError as exc:
        return {"success": False, "row": number, "message": f"row {number}: {exc}"}
    return {"row": number, **result.to_dict()}


def summary_line(result: dict[str, Any]) -> str:
    """One readable line per goal."""
    if not result["success"]:
        return f"FAILED  {result['message']}"
    clearance = result["min_clearance_m"]
    clear = "no obstacles" if clearance is None else f"min clearance {clearance:.2f} m"
    joints = ", ".join(f"{v:.1f}" for v in result["joints_deg"])
    return (f"OK      error {result['position_error_m'] * 1000:.3f} mm, {clear}, "
            f"plan {result['plan_time_s'] * 1000:.0f} ms, motion {result['duration_s']:.1f} s, "
            f"joints [{joints}] deg")


def add_cylinders(config: PlannerConfig, result: PlanResult, out: dict[str, Any]) -> None:
    """The cylinder trajectory (hydraulics model) beside the joint trajectory."""
    if result.trajectory is None:
        out["cylinders"] = None
        return
    traj = result.trajectory
    cyl = config.hydraulics.cylinder_trajectory(traj.t, traj.q, traj.qd)
    q_from, q_to = result.start, result.joints[None, :]
    out["cylinders"] = {
        "t": cyl.t.tolist(),
        "stroke_m": cyl.stroke.tolist(),
        "rod_speed_m_s": cyl.rod_speed.tolist(),
        "flow_l_min": cyl.flow.tolist(),
        "valve_current_ma": cyl.valve_current.tolist(),
        "oil_volume_l": cyl.oil_volume_l.tolist(),
        "total_oil_volume_l": cyl.total_oil_volume_l,
        "hydraulic_work_j": float(config.hydraulics.hydraulic_work(q_from, q_to)[0]),
    }


def run(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.batch is not None and (args.goal is not None or args.start is not None):
        raise UsageError("--batch cannot be combined with --start/--goal")
    if args.batch is None and args.goal is None:
        raise UsageError("give --goal X Y Z or --batch GOALS.csv")
    if args.convergence_seeds < 1:
        raise UsageError(f"--convergence-seeds must be at least 1, got {args.convergence_seeds}")
    config, scene = load_setup(args)
    planner = Planner(config, scene)
    if args.batch is not None:
        for number, row in batch_rows(args.batch, config.boom.n_joints):
            result = plan_row(planner, number, row, args.seed)
            print(json.dumps(result) if args.json_lines or args.json else summary_line(result),
                  flush=True)
        return 0
    start = parse_start(args.start, config, "--start")
    try:
        result = planner.plan(start, np.asarray(args.goal), seed=args.seed)
    except ValueError as exc:
        raise UsageError(f"--start: {exc}") from None
    out = result.to_dict()
    if args.cylinders:
        add_cylinders(config, result, out)
    if args.plot is not None or args.convergence is not None:
        from . import plotting  # matplotlib only when drawing
        if args.plot is not None:
            plotting.plot_plan(planner, result, args.plot,
                               cylinders=out.get("cylinders") if args.cylinders else None)
        if args.convergence is not None:
            plotting.plot_convergence(config, scene, start, np.asarray(args.goal),
                                      args.convergence, seeds=args.convergence_seeds)
    print(json.dumps(out) if args.json or args.json_lines else summary_line(out))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    try:
        return run(argv)
    except UsageError as exc:
        print(f"boom-plan: error: {exc}", file=sys.stderr)
    except ConfigError as exc:
        print(f"boom-plan: config error: {exc}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
