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

"""The benchmark: ``make bench`` (full run) or ``python bench/run.py --quick`` (a small one).

Runs our planner (improved PSO with both Eq. 5 readings, standard PSO) and the peers (pyswarms,
SLSQP, ikpy) on every goal set of :mod:`goals` (the hard scenes of issue 16: ours on every goal,
the peers on the first few of each scene), times a fresh ``boom-plan`` process (cold start),
profiles where a plan's time goes, and writes ``bench/results.json`` and ``bench/results.md``
(per-case records go to ``bench/out/records.json``).  Fig. 8 (improved against standard PSO) is
``bench/fig8.py``'s, reported in ``bench/fig8.md``.  Everything is seeded.  Goal sets run in
``--jobs`` worker processes (default 1, so that plans are timed on an otherwise idle machine; 2 is
one per core of the 2-core target machine; each set runs its plans one at a time), so a plan's time
is one core's, shared with whatever else the machine runs.  Every plan of every solver runs
:data:`TIMED_RUNS` times, in separate passes over its set (our planners' collision caches cleared
before each plan), and keeps its fastest time: the speed of this shared machine varies from second
to second. Each set's planners are warmed up first (``Planner.warm_up``: the lattice for wound-in
starts), as ``planner_node`` does before its first goal.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import math
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from boom_planner.budget import LatticeBudget, SearchBudget  # noqa: E402
from boom_planner.planner import Planner  # noqa: E402

import goals  # noqa: E402
import report  # noqa: E402
import solvers  # noqa: E402
from profile_plan import profile_plans  # noqa: E402

HERE = Path(__file__).resolve().parent
#: (paper seeds, random goals per boom, goals per scene, profiled plans, scene goals for the
#: comparison variants, goals per hard scene, hard-scene goals for the peers).  The comparison
#: variants (Eq. 5 as printed, standard PSO, energy profile) get the first goals of each shipped
#: scene and none of the hard scenes, the peers the first goals of each hard scene, to keep
#: ``make bench`` within about 15 minutes; the improved PSO gets all.
FULL = (20, 200, 50, 40, 15, 25, 5)
QUICK = (3, 12, 6, 6, 3, 3, 1)
#: Variants that run on the reduced share of the scene goals.
SCENE_SUBSET_VARIANTS = ("improved_half_cosine", "standard", "improved_energy")
#: Our variants: name -> (algorithm, Eq. 5 reading, weight profile).  ``improved`` is the shipped
#: configuration (balanced profile); ``improved_energy`` weighs Eq. 8 most (Fig. 4), what SLSQP
#: minimises alone, for the energy comparison.
VARIANTS = {"improved": ("improved", "paper", "balanced"),
            "improved_half_cosine": ("improved", "half_cosine", "balanced"),
            "standard": ("standard", "paper", "balanced"),
            "improved_energy": ("improved", "paper", "energy")}
#: Runs of each plan, of which the fastest is timed (every solver alike).  The same ten
#: power-line plans, run again and again for a minute on this 2-core machine, took 373-680 ms,
#: in spells of a second or two; a single run put that noise into every percentile (benchmark
#: runs ten minutes apart: median 47 vs 74 ms in the building scene).  Noise only adds time.
TIMED_RUNS = 2
NO_OBSTACLE_SETS = ("paper_s5", "paper_s6", "random_paper_sim", "random_46m")
RANDOM_SETS = ("random_paper_sim", "random_46m")
SCENE_SETS = ("scene_two_boxes", "scene_power_line", "scene_building")
#: Peers of the hard scenes (on their first goals; the comparison variants skip them).
PEERS = ("pyswarms", "slsqp", "ikpy")
#: Fresh ``boom-plan`` processes timed per cold-start case.
COLD_RUNS = 3
#: The cold-start case: a wound-in start among obstacles, whose plan needs the lattice.
COLD_CASE = ("config/boom_46m.yaml", "config/scenes/power_line.yaml",
             ("268.22", "43.7", "15.42", "120.67", "80.6", "106.37"),
             ("-37.006", "-1.018", "0.187"))


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def is_hard(set_name: str) -> bool:
    """Whether a set is one of the hard scenes (named ``kind/scene``)."""
    return "/" in set_name


def run_set(goal_set: goals.GoalSet, variant_cases: int, peer_cases: int,
            budget: SearchBudget) -> dict[str, list[solvers.Record]]:
    """Every solver on every case of one set (comparison variants: ``variant_cases`` of a
    shipped scene's and none of a hard scene's; peers: ``peer_cases`` of a hard scene's)."""
    config, scene = goals.load(goal_set.config_path, goal_set.scene_path)
    hard = is_hard(goal_set.name)
    runners: dict[str, tuple[Planner, Callable[[Planner, goals.Case], solvers.Record]]] = {}
    for name, (algorithm, schedule, profile) in VARIANTS.items():
        if hard and name != "improved":
            continue
        runners[name] = (Planner(solvers.variant(config, algorithm, schedule, profile), scene,
                                 budget=budget), solvers.ours(name))
    peer_planner = runners["improved"][0]
    peer_planner.warm_up()      # as planner_node does before its first goal (the lattice, ~3 s)
    runners["pyswarms"] = (peer_planner, solvers.pyswarms_solve)
    runners["slsqp"] = (peer_planner, solvers.slsqp_solve)
    runners["ikpy"] = (peer_planner, solvers.ikpy_solver(config.boom))
    records: dict[str, list[solvers.Record]] = {}
    for name, (planner, solve) in runners.items():
        began = time.perf_counter()
        cases = goal_set.cases
        if goal_set.scene_path is not None and name in SCENE_SUBSET_VARIANTS:
            cases = cases[:variant_cases]
        if hard and name in PEERS:
            cases = cases[:peer_cases]
        records[name] = timed(solve, planner, cases)
        ok = np.mean([r.success for r in records[name]])
        log(f"  {goal_set.name:18s} {name:15s} {len(cases):4d} cases, {100 * ok:5.1f} % in "
            f"{time.perf_counter() - began:6.1f} s")
    return records


def timed(solve: Callable[[Planner, goals.Case], solvers.Record], planner: Planner,
          cases: list[goals.Case]) -> list[solvers.Record]:
    """``cases`` solved in :data:`TIMED_RUNS` passes over all of them (so that the runs of a
    case lie seconds apart, not in one slow spell of the machine), each plan from the same state
    (the coarse leg verdicts ``planner`` kept from earlier plans forgotten): the first pass's
    records with each case's fastest time."""
    passes = []
    for _ in range(TIMED_RUNS):
        runs = []
        for case in cases:
            planner.forget()
            runs.append(solve(planner, case))
        passes.append(runs)
    records = []
    for case, runs in zip(cases, zip(*passes)):
        first = runs[0]
        if any(r.joints != first.joints or r.success != first.success for r in runs[1:]):
            log(f"  {case.set_name} seed {case.seed}: {first.solver} answered differently when "
                "run again")
        records.append(replace(first, time=min(r.time for r in runs), first_time=first.time))
    return records


def pooled(records: dict[str, dict[str, list[solvers.Record]]], sets: tuple[str, ...],
           solver: str) -> list[solvers.Record]:
    return [r for s in sets if s in records for r in records[s][solver]]


def targets(records: dict[str, dict[str, list[solvers.Record]]],
            cold: dict[str, Any]) -> list[dict[str, Any]]:
    """The issue's targets, each with its measured value and verdict."""
    out: list[dict[str, Any]] = []

    def add(name: str, value: str, met: bool) -> None:
        out.append({"target": name, "value": value, "met": bool(met)})

    for case in ("paper_s5", "paper_s6"):
        rs = records[case]["improved"]
        worst = max(r.error for r in rs)
        add(f"{case}: error <= 1 mm on every seed", f"max {worst * 1e3:.3g} mm over {len(rs)} "
            f"seeds, {sum(r.success for r in rs)}/{len(rs)} successful", worst <= 1e-3
            and all(r.success for r in rs))
    for label, sets, goal in (("random reachable goals", RANDOM_SETS, 0.995),
                              ("obstacle scenes", SCENE_SETS, 0.98)):
        rs = pooled(records, sets, "improved")
        rate = np.mean([r.success for r in rs])
        per = ", ".join(f"{s}: {100 * np.mean([r.success for r in records[s]['improved']]):.1f} %"
                        for s in sets)
        add(f"{label}: >= {100 * goal:.1f} % solved", f"{100 * rate:.1f} % of {len(rs)} ({per})",
            rate >= goal)
    timing = (("without obstacles", NO_OBSTACLE_SETS, 20.0, 50.0),
              ("obstacle scenes with <= 4 obstacles (two_boxes, power_line)",
               ("scene_two_boxes", "scene_power_line"), 60.0, 150.0),
              ("building scene (5 obstacles incl. ground)", ("scene_building",), 60.0, 150.0))
    for label, sets, median_goal, p95_goal in timing:
        rs = pooled(records, sets, "improved")
        t = np.array([r.time for r in rs]) * 1e3
        once = np.array([r.first_time for r in rs]) * 1e3
        med, p95 = float(np.median(t)), float(np.percentile(t, 95))
        add(f"plan time {label}: median <= {median_goal:g} ms, p95 <= {p95_goal:g} ms",
            f"median {med:.1f} ms, p95 {p95:.1f} ms (the first pass alone: "
            f"{np.median(once):.1f} / {np.percentile(once, 95):.1f} ms)",
            med <= median_goal and p95 <= p95_goal)
    all_sets = tuple(s for s in records if not is_hard(s))    # (every solver on every goal)
    slsqp = pooled(records, all_sets, "slsqp")
    for solver, label in (("improved_energy", "energy profile (Fig. 4)"),
                          ("improved", "shipped balanced profile (Fig. 6)")):
        energy = report.paired_energy(pooled(records, all_sets, solver), slsqp)
        add(f"median energy (Eq. 8) <= SLSQP's on goals both solve, ours with the {label}",
            f"{energy['energy'][0]:.3f} vs {energy['energy'][1]:.3f} rad on {energy['goals']} "
            f"goals (ours lower or equal on {100 * energy['share_lower_or_equal']:.0f} %)",
            energy["energy"][0] <= energy["energy"][1])
    hard = tuple(s for s in records if is_hard(s))
    if hard:
        every = hard + SCENE_SETS
        rs = pooled(records, every, "improved")
        t = np.array([r.time for r in rs]) * 1e3
        rate = float(np.mean([r.success for r in rs]))
        add("hard and shipped scenes (issue 16): >= 99.5 % solved",
            f"{100 * rate:.1f} % of {len(rs)} ({len(pooled(records, hard, 'improved'))} hard)",
            rate >= 0.995)
        add("hard and shipped scenes: median <= 40 ms, p95 <= 150 ms, none over 1 s",
            f"median {np.median(t):.1f} ms, p95 {np.percentile(t, 95):.1f} ms, "
            f"slowest {t.max():.0f} ms",
            np.median(t) <= 40.0 and np.percentile(t, 95) <= 150.0 and t.max() <= 1000.0)
    if cold:
        warm = max(cold["cached_s"])
        add("cold start: first plan of a fresh boom-plan among obstacles <= 1 s wall",
            f"{', '.join(f'{v:.2f}' for v in cold['cached_s'])} s with the lattice cached on "
            f"disk; {', '.join(f'{v:.2f}' for v in cold['empty_s'])} s with an empty cache",
            warm <= 1.0)
    return out


def cold_start(runs: int) -> dict[str, Any]:
    """Wall time (s) of fresh ``boom-plan`` processes planning :data:`COLD_CASE` (imports, config
    and scene, the lattice, the plan): with an empty lattice cache, then with it filled."""
    import os
    import subprocess
    import tempfile
    config, scene, start, goal = COLD_CASE
    command = [str(Path(sys.executable).parent / "boom-plan"), "--config", config,
               "--obstacles", scene, "--start", *start, "--goal", *goal, "--seed", "1"]
    out: dict[str, Any] = {"command": " ".join(command[1:]), "empty_s": [], "cached_s": []}
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "BOOM_PLANNER_CACHE_DIR": cache}
            for label in ("empty_s", "cached_s"):
                began = time.perf_counter()
                done = subprocess.run(command, env=env, cwd=goals.ROOT, capture_output=True,
                                      text=True)
                out[label].append(time.perf_counter() - began)
                if done.returncode != 0 or not done.stdout.startswith("OK"):
                    log(f"  cold start: {done.stdout.strip()} {done.stderr.strip()}")
    log(f"  cold start: empty cache {out['empty_s']}, cached {out['cached_s']}")
    return out


def parse_budget(items: list[str]) -> SearchBudget:
    """``FIELD=VALUE`` items (``lattice.FIELD`` for the lattice) as a :class:`SearchBudget`."""
    fields: dict[str, Any] = {}
    lattice: dict[str, Any] = {}
    for item in items:
        name, _, text = item.partition("=")
        value = json.loads(text if text[:1] in "[0123456789.-" else f'"{text}"')
        if isinstance(value, list):
            value = tuple(value)
        if name.startswith("lattice."):
            lattice[name.split(".", 1)[1]] = value
        else:
            fields[name] = value
    return replace(SearchBudget(), **fields, lattice=replace(LatticeBudget(), **lattice))


def failures(records: dict[str, dict[str, list[solvers.Record]]],
             sets: list[goals.GoalSet], limit: int = 12) -> list[dict[str, Any]]:
    """Our (improved) planner's failures with what reproduces them."""
    cases = {(c.set_name, c.seed): (g, c) for g in sets for c in g.cases}
    out = []
    for set_name, by_solver in records.items():
        for r in by_solver["improved"]:
            if r.success:
                continue
            g, c = cases[(set_name, r.seed)]
            out.append({"set": set_name, "config": str(g.config_path.relative_to(goals.ROOT)),
                        "scene": (str(g.scene_path.relative_to(goals.ROOT))
                                  if g.scene_path else None),
                        "start_deg": [round(float(v), 3) for v in np.rad2deg(c.start)],
                        "goal": [round(float(v), 4) for v in c.goal], "seed": c.seed,
                        "error_mm": r.error * 1e3, "time_ms": r.time * 1e3,
                        "message": r.message})
    return out[:limit] if limit else out


def markdown(result: dict[str, Any], descriptions: dict[str, str]) -> str:
    """``bench/results.md``."""
    m = result["machine"]
    lines = ["# Benchmark results", "",
             f"Generated by `make bench` ({'quick' if result['quick'] else 'full'} run) on "
             f"{m['date']}, commit `{m['commit']}`.", "",
             f"Machine: {m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, "
             f"numpy {m['numpy']}, scipy {m['scipy']}, python-fcl {m['python-fcl']}, "
             f"pyswarms {m['pyswarms']}, ikpy {m['ikpy']}.  The machine is shared; times are "
             f"wall-clock, one plan at a time, the faster of {TIMED_RUNS} runs in separate "
             "passes over the set (see `bench/run.py`).", "",
             "Success = outlet error ≤ 1 mm, joints in limits, whole path collision-free.  Our "
             "planner verifies its own path (FCL along the timed trajectory, via-points where "
             "needed); a peer returns a configuration only, so its path is the straight joint "
             "leg from the start, checked with `planner.verify_path`.  Our time is the whole "
             "plan (swarm, refinement, trajectory, verification); a peer's is its solve alone.  "
             "Energy, oil and clearance are medians over the solver's successes (oil: "
             "`hydraulics.oil_volume_between`).", "",
             "## Targets", "", "| target | measured | met |", "|---|---|---|"]
    for t in result["targets"]:
        lines.append(f"| {t['target']} | {t['value']} | {'met' if t['met'] else 'NOT met'} |")
    lines += ["", "## Results per goal set"]
    lines += report.results_table(result["summary"], descriptions)
    lines += ["", "## Energy against SLSQP (goals both solve)", "",
              "SLSQP minimises Eq. 8 alone; ours minimises Eq. 14, with the shipped balanced "
              "profile (which also weighs flexibility and tilt) and with the energy profile.", "",
              "| set | ours | goals | Eq. 8 ours / SLSQP (rad) | oil ours / SLSQP (L) | "
              "ours ≤ SLSQP |", "|---|---|---|---|---|---|"]
    for set_name, by_solver in result["energy_vs_slsqp"].items():
        for solver, e in by_solver.items():
            lines.append(f"| {set_name} | {solver} | {e['goals']} | "
                         f"{report._f(e['energy'][0], 3)} / {report._f(e['energy'][1], 3)} | "
                         f"{report._f(e['oil_litres'][0])} / {report._f(e['oil_litres'][1])} | "
                         f"{report._f(100 * e['share_lower_or_equal'], 0)} % |")
    if result.get("kinds"):
        lines += ["", "## Hard scenes (issue 16), per kind", "",
                  "Scenes in `bench/scenes/` (46 m boom, the truck's cab and outriggers in each), "
                  f"{result['sizes']['hard_goals_per_scene']} goals per scene; every goal is the "
                  "outlet of a configuration 0.1 m beyond every clearance with no arms crossing "
                  "(`bench/goals.py`, `hard_set`), 30 % of the starts the transport pose, 60 % of "
                  "the goals such that position-only IK from the start collides.  The peers "
                  f"run on the first {result['sizes']['hard_goals_for_peers']} goals of each "
                  "scene.", ""] + report.kind_table(result["kinds"])
    lines += ["", "## Improved against standard PSO (Fig. 8)", "",
              "See [fig8.md](fig8.md) (`bench/fig8.py`)."]
    cold = result.get("cold_start")
    if cold:
        lines += ["", "## Cold start", "",
                  f"Fresh processes of `boom-plan {cold['command']}` (a wound-in start whose "
                  "plan needs the lattice), wall time including imports, "
                  f"{len(cold['empty_s'])} runs each: with an empty lattice cache "
                  f"{', '.join(f'{v:.2f}' for v in cold['empty_s'])} s (the lattice is built "
                  "and saved), then with it cached "
                  f"{', '.join(f'{v:.2f}' for v in cold['cached_s'])} s "
                  "(`boom_planner/lattice_cache.py`)."]
    lines += ["", "## Where a plan's time goes",
              "", "Exclusive wall time per (phase, kind of work), by timers wrapped around the "
              "core's functions (`bench/profile_plan.py`); improved PSO."]
    for name, profile in result["profile"].items():
        lines += ["", f"### {name}", ""] + report.profile_table(profile)
    lines += ["", "## Failures of our planner (improved PSO)", "",
              f"{result['failure_count']} failures in all; the first ones, each reproducible "
              "with `Planner(load_config(config), load_scene(scene)).plan(deg2rad(start), goal, "
              "seed)`:", "", "| set | seed | start (deg) | goal (m) | error (mm) | time (ms) | "
              "message |", "|---|---|---|---|---|---|---|"]
    for f in result["failures"]:
        lines.append(f"| {f['set']} | {f['seed']} | {f['start_deg']} | {f['goal']} | "
                     f"{f['error_mm']:.3g} | {f['time_ms']:.0f} | {f['message']} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small run for development")
    parser.add_argument("--out", type=Path, default=HERE / "results.json")
    parser.add_argument("--markdown", type=Path, default=HERE / "results.md")
    parser.add_argument("--budget", action="append", default=[], metavar="FIELD=VALUE",
                        help="a SearchBudget field (lattice.FIELD for the lattice) other than "
                        "its default, e.g. restart_seeds=128; repeatable (bench/TUNING.md)")
    parser.add_argument("--no-hard", action="store_true", help="leave out the hard scenes")
    parser.add_argument("--jobs", type=int, default=1,
                        help="worker processes (goal sets); the default 1 times plans on an "
                        "otherwise idle machine (2 workers on 2 cores: 18 -> 21 ms median)")
    args = parser.parse_args(argv)
    (paper_seeds, random_goals, scene_goals, profiled, variant_cases, hard_goals,
     peer_cases) = QUICK if args.quick else FULL
    budget = parse_budget(args.budget)
    began = time.perf_counter()
    host = report.machine()
    solvers.quiet_pyswarms()
    sets = goals.goal_sets(paper_seeds, random_goals, scene_goals)
    if not args.no_hard:
        sets += goals.hard_sets(hard_goals)
    descriptions = {g.name: g.description for g in sets}
    # Slowest sets first, so the workers finish together.
    ordered = sorted(sets, key=lambda g: (g.scene_path is None, -len(g.cases)))
    with multiprocessing.get_context("spawn").Pool(max(args.jobs, 1),
                                                   initializer=solvers.quiet_pyswarms) as pool:
        done = pool.starmap(run_set, [(g, variant_cases, peer_cases, budget) for g in ordered],
                            chunksize=1)
    records = {g.name: r for g in sets for h, r in zip(ordered, done) if h.name == g.name}
    log("cold start")
    cold = cold_start(COLD_RUNS)
    log("profile")
    profile: dict[str, Any] = {}
    by_name = {g.name: g for g in sets}
    hard_names = tuple(g.name for g in sets if is_hard(g.name))
    for label, names in (("without obstacles (random goals, both booms)", RANDOM_SETS),
                         ("obstacle scenes (all three)", SCENE_SETS),
                         ("hard scenes (issue 16)", hard_names)):
        if not names:
            continue
        cases = [c for n in names for c in by_name[n].cases[:max(1, profiled // len(names))]]
        planners = {n: Planner(*goals.load(by_name[n].config_path, by_name[n].scene_path),
                               budget=budget) for n in names}
        for planner in planners.values():
            planner.warm_up()   # (this process has not built the lattices the workers did)
        parts = [profile_plans(planners[n], [c for c in cases if c.set_name == n])
                 for n in names]
        profile[label] = merge_profiles(parts)
    all_failures = failures(records, sets, limit=0)
    result = {
        "quick": args.quick, "machine": host,
        "sizes": {"paper_seeds": paper_seeds, "random_goals": random_goals,
                  "scene_goals": scene_goals, "scene_goals_comparison_variants": variant_cases,
                  "hard_goals_per_scene": hard_goals, "hard_goals_for_peers": peer_cases},
        "budget": asdict(budget),
        "summary": {s: {k: report.summarise(v) for k, v in by.items()}
                    for s, by in records.items()},
        "energy_vs_slsqp": {s: {solver: report.paired_energy(by[solver], by["slsqp"])
                                for solver in ("improved", "improved_energy") if solver in by}
                            for s, by in records.items()},
        "kinds": report.kinds(records, goals.HARD_KINDS, SCENE_SETS),
        "cold_start": cold, "profile": profile,
        "targets": targets(records, cold),
        "failure_count": len(all_failures), "failures": all_failures[:15],
        "wall_time_s": time.perf_counter() - began,
    }
    args.out.write_text(json.dumps(result, indent=1, default=_jsonable))
    raw = HERE / "out"
    raw.mkdir(exist_ok=True)
    (raw / "records.json").write_text(json.dumps(
        {s: {k: [asdict(r) for r in v] for k, v in by.items()} for s, by in records.items()},
        default=_jsonable))
    args.markdown.write_text(markdown(result, descriptions))
    log(f"done in {result['wall_time_s']:.0f} s: {args.out}, {args.markdown}")
    return 0


def merge_profiles(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-plan averages over several profiled sets, weighted by their plan counts."""
    plans = sum(p["plans"] for p in parts)
    cells: dict[tuple[str, str], list[float]] = {}
    for p in parts:
        for row in p["rows"]:
            cell = cells.setdefault((row["phase"], row["kind"]), [0.0, 0.0])
            cell[0] += row["ms_per_plan"] * p["plans"]
            cell[1] += row["calls_per_plan"] * p["plans"]
    total = sum(p["ms_per_plan"] * p["plans"] for p in parts) / plans
    rows = [{"phase": k[0], "kind": k[1], "ms_per_plan": v[0] / plans,
             "share": v[0] / plans / total, "calls_per_plan": v[1] / plans}
            for k, v in sorted(cells.items(), key=lambda kv: -kv[1][0])]
    return {"plans": plans, "ms_per_plan": total, "rows": rows}


def _jsonable(value: Any) -> Any:
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float) and math.isinf(value):
        return None
    raise TypeError(f"cannot serialise {type(value)}")


if __name__ == "__main__":
    raise SystemExit(main())
