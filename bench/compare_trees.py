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

"""Two checkouts of the planner on issue 16's 550 plans, interleaved: which is faster here, now.

``python bench/compare_trees.py OLD NEW [--goal-seed N] [--random-scenes SEED]``, where OLD and
NEW are checkouts (e.g. ``git worktree add /tmp/old 5ef110e``; with ``--random-scenes``, the hard
sets on random scenes of the four kinds, :mod:`random_scenes`, drawn by this checkout).  Each
runs in its own worker process (this file with ``--worker``, importing that checkout's
``boom_planner`` and ``bench``), and the plans alternate between them: each plan by OLD, then
by NEW, twice, the faster of each kept (what earlier plans left forgotten before each,
after ``Planner.warm_up``, as :func:`run.timed`: ``Planner.forget``).  The
machine's speed drifts by 5-15 % over minutes (``bench/results.md``); two separate benchmark
runs compare that drift, this compares the code.  Prints solved, median / p95 / slowest, the
plans over 150 ms and the total motion time of each, and how many paths differ; writes
``bench/out/compare_trees.json`` (every plan's time, success, duration and path digest).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _sets(goals, run, seed: int, random_scenes: str | None = None) -> list:
    """The 550 plans, or with ``random_scenes`` (JSON: the scene directory and the kinds of
    :func:`random_scenes.write_scenes`) the hard sets' on those scenes.  Through the module's
    globals, which the older checkouts' :func:`goals.hard_sets` read too."""
    if random_scenes is not None:
        directory, kinds = json.loads(random_scenes)
        goals.HARD_SCENES = Path(directory)
        goals.HARD_KINDS = {kind: (text, tuple(names)) for kind, (text, names) in kinds.items()}
        return goals.hard_sets(run.FULL[5], seed)
    every = goals.goal_sets(1, 1, run.FULL[2], seed)
    return goals.hard_sets(run.FULL[5], seed) + [s for s in every if s.name in run.SCENE_SETS]


def worker(tree: Path, seed: int, random_scenes: str | None) -> None:
    """Plan the (set, case) pairs read from stdin with ``tree``'s planner; one JSON line each."""
    sys.path[:0] = [str(tree), str(tree / "bench")]
    import goals
    import run
    from boom_planner.planner import Planner
    sets = _sets(goals, run, seed, random_scenes)
    planners: dict[int, Planner] = {}
    print("ready", flush=True)
    for line in sys.stdin:
        i, j = map(int, line.split())
        if i not in planners:
            planners.clear()
            config, scene = goals.load(sets[i].config_path, sets[i].scene_path)
            planners[i] = Planner(config, scene)
            planners[i].warm_up()
        planner, case = planners[i], sets[i].cases[j]
        # (each plan from the same state; checkouts before Planner.forget forget the leg
        # verdicts only, and their second run of a plan finds its meeting maps kept)
        getattr(planner, "forget", planner.collision.forget)()
        began = time.perf_counter()
        result = planner.plan(case.start, case.goal, seed=case.seed)
        elapsed = time.perf_counter() - began
        ok = bool(result.success and result.collision_free)
        print(json.dumps([elapsed, ok, result.trajectory.duration if ok else None,
                          hashlib.sha1(result.trajectory.waypoints.tobytes()).hexdigest()
                          if ok else ""]), flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--goal-seed", type=int, default=None)
    parser.add_argument("--random-scenes", type=int, metavar="SEED",
                        help="the hard sets on random scenes of the four kinds drawn from SEED "
                             "(bench/random_scenes.py) instead of the 550 plans")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--scenes", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:                 # (before this checkout's bench modules are imported)
        worker(args.old, args.goal_seed, args.scenes)
        return 0
    sys.path.insert(0, str(HERE))
    import goals
    import numpy as np
    import run
    seed = (goals.GOAL_SEED + (args.random_scenes or 0) if args.goal_seed is None
            else args.goal_seed)             # (as bench/scenes_bench.py draws them)
    scenes = None
    if args.random_scenes is not None:
        import random_scenes
        import scenes_bench
        directory = HERE / "out" / "random_scenes" / str(args.random_scenes)
        scenes = json.dumps([str(directory), random_scenes.write_scenes(
            args.random_scenes, directory, scenes_bench.transport_clear)])
    trees = [args.old.resolve(), args.new.resolve()]
    workers = [subprocess.Popen([sys.executable, __file__, str(tree), str(tree), "--worker",
                                 "--goal-seed", str(seed)] + (["--scenes", scenes] if scenes
                                                              else []),
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                cwd=tree) for tree in trees]
    for process in workers:
        if process.stdout.readline().strip() != "ready":
            raise SystemExit("a worker did not start")
    sets = _sets(goals, run, seed, scenes)
    best: list[list] = [[], []]
    for i, goal_set in enumerate(sets):
        for j in range(len(goal_set.cases)):
            fastest: list = [None, None]
            for _ in range(run.TIMED_RUNS):
                for k, process in enumerate(workers):
                    process.stdin.write(f"{i} {j}\n")
                    process.stdin.flush()
                    answer = json.loads(process.stdout.readline())
                    if fastest[k] is None or answer[0] < fastest[k][0]:
                        fastest[k] = answer
            for k in range(2):
                best[k].append(fastest[k])
    for process in workers:
        process.stdin.close()
        process.wait()
    for tree, rows in zip(trees, best):
        t = np.array([r[0] for r in rows]) * 1e3
        motion = sum(r[2] for r in rows if r[1])
        print(f"{str(tree):32s} solved {sum(r[1] for r in rows)} / {len(rows)}, "
              f"{np.median(t):.1f} / {np.percentile(t, 95):.1f} / {t.max():.0f} ms, "
              f"{int((t > 150).sum())} over 150 ms, motion {motion:.0f} s")
    print(f"paths that differ: {sum(a[3] != b[3] for a, b in zip(*best))}")
    out = HERE / "out"
    out.mkdir(exist_ok=True)
    (out / "compare_trees.json").write_text(json.dumps(
        {"trees": [str(t) for t in trees], "goal_seed": seed,
         "plans": [[s.name, c.seed] for s in sets for c in s.cases], "results": best}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
