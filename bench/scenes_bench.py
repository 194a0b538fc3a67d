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

"""Issue 16's part of the benchmark alone: our planner on the hard and the shipped scenes, and the
cold start (``python bench/scenes_bench.py``, a few minutes where ``make bench`` takes half an
hour).

The same goal sets (:func:`goals.hard_sets`, the shipped scenes of :func:`goals.goal_sets`), the
same timing (:func:`run.timed`: each plan's fastest of :data:`run.TIMED_RUNS` passes, the
collision caches forgotten before each, after ``Planner.warm_up``) and the same cold-start
processes (:func:`run.cold_start`) as ``bench/run.py``; the peers and the comparison variants
are left out.  Prints per kind and pooled: solved, median / p95 / slowest plan time, and the
failures with their messages (``--free``: also the sets without obstacles, pooled as in
``bench/run.py``'s free-space target); writes ``bench/out/scenes.json``.  ``--random-scenes
SEED``: the hard sets' goals on random scenes of the four kinds instead
(:mod:`random_scenes`), scenes the planner was not tuned on.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from boom_planner.planner import Planner  # noqa: E402

import goals  # noqa: E402
import random_scenes  # noqa: E402
import run  # noqa: E402
import solvers  # noqa: E402

HERE = Path(__file__).resolve().parent


def summary(records: list[solvers.Record]) -> str:
    """Solved share and median / p95 / slowest time (ms) of ``records``."""
    if not records:
        return "no goals"
    t = np.array([r.time for r in records]) * 1e3
    solved = 100 * np.mean([r.success for r in records])
    return (f"{len(records)} goals, {solved:.1f} % solved, {np.median(t):.1f} / "
            f"{np.percentile(t, 95):.1f} / {t.max():.0f} ms")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", type=int, default=run.FULL[5], help="goals per hard scene")
    parser.add_argument("--shipped", type=int, default=run.FULL[2],
                        help="goals per shipped scene")
    parser.add_argument("--cold-runs", type=int, default=run.COLD_RUNS)
    parser.add_argument("--free", action="store_true",
                        help="also the goal sets without obstacles (paper cases, random goals)")
    parser.add_argument("--goal-seed", type=int, default=None,
                        help="draw every random goal and start from this seed instead of the "
                             f"bench's {goals.GOAL_SEED} (a fresh draw of the same kinds; with "
                             "--random-scenes SEED, default GOAL_SEED + SEED)")
    parser.add_argument("--random-scenes", type=int, metavar="SEED",
                        help="instead of the hard and shipped scenes, random scenes of the four "
                             "kinds drawn from SEED (bench/random_scenes.py, written to "
                             "bench/out/random_scenes/SEED)")
    args = parser.parse_args(argv)
    if args.goal_seed is None:          # (random scenes: their starts drawn afresh too)
        args.goal_seed = goals.GOAL_SEED + (args.random_scenes or 0)
    began = time.perf_counter()
    every_set = goals.goal_sets(run.FULL[0] if args.free else 1, run.FULL[1] if args.free else 1,
                                args.shipped, args.goal_seed)
    shipped = [s for s in every_set if s.name in run.SCENE_SETS]
    free = [s for s in every_set if s.name in run.NO_OBSTACLE_SETS] if args.free else []
    kinds = goals.HARD_KINDS
    if args.random_scenes is None:
        sets = goals.hard_sets(args.goals, args.goal_seed) + shipped
    else:
        directory = HERE / "out" / "random_scenes" / str(args.random_scenes)
        kinds = random_scenes.write_scenes(args.random_scenes, directory, transport_clear)
        sets, shipped = goals.hard_sets(args.goals, args.goal_seed, kinds, directory), []
    solve = solvers.ours("improved")
    records: dict[str, list[solvers.Record]] = {}
    for goal_set in sets:
        config, scene = goals.load(goal_set.config_path, goal_set.scene_path)
        planner = Planner(config, scene)
        planner.warm_up()
        records[goal_set.name] = run.timed(solve, planner, goal_set.cases)
        run.log(f"{goal_set.name:28s} {summary(records[goal_set.name])}")
    groups = {kind: [s for s in records if s.split("/")[0] == kind] for kind in kinds}
    if shipped:
        groups["shipped scenes"] = [s.name for s in shipped]
    print(f"\nour planner (improved PSO), {run.TIMED_RUNS} passes, fastest kept:")
    for kind, names in groups.items():
        pooled = [r for n in names for r in records[n]]
        transport = [r for n in names for r, c in zip(records[n], _cases(sets, n))
                     if np.array_equal(c.start, goals.load(c.config_path, None)[0]
                                       .boom.transport_pose)]
        print(f"{kind:16s} {summary(pooled)}; transport starts: {summary(transport)}")
    every = [r for rs in records.values() for r in rs]
    print(f"{'all':16s} {summary(every)}")
    for goal_set in free:
        config, scene = goals.load(goal_set.config_path, goal_set.scene_path)
        planner = Planner(config, scene)
        planner.warm_up()
        records[goal_set.name] = run.timed(solve, planner, goal_set.cases)
    if free:
        print(f"{'no obstacles':16s} "
              f"{summary([r for s in free for r in records[s.name]])}")
    failed = [r for rs in records.values() for r in rs if not r.success]
    for r in failed:
        print(f"  failed {r.set_name} seed {r.seed} ({r.time * 1e3:.0f} ms): {r.message}")
    cold = run.cold_start(args.cold_runs) if args.cold_runs else {}
    if cold:
        print(f"cold start: empty cache {', '.join(f'{v:.2f}' for v in cold['empty_s'])} s; "
              f"cached {', '.join(f'{v:.2f}' for v in cold['cached_s'])} s")
    out = HERE / "out"
    out.mkdir(exist_ok=True)
    (out / "scenes.json").write_text(json.dumps(
        {"records": {s: [asdict(r) for r in rs] for s, rs in records.items()}, "cold": cold,
         "wall_time_s": time.perf_counter() - began}, default=run._jsonable))
    print(f"done in {time.perf_counter() - began:.0f} s")
    return 0


def transport_clear(scene_path: Path) -> bool:
    """Whether the 46 m boom's transport pose is clear in the scene file (FCL)."""
    config, scene = goals.load(goals.BOOM_46M, scene_path)
    return bool(Planner(config, scene).collision.verify(
        config.boom.transport_pose[None, :]).collision_free)


def _cases(sets: list[goals.GoalSet], name: str) -> list[goals.Case]:
    return next(s.cases for s in sets if s.name == name)


if __name__ == "__main__":
    raise SystemExit(main())
