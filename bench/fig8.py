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

"""Fig. 8 of Jin & Wu (2013) with boom_planner's own swarm: which reading of Eq. 4-7 wins.

``python bench/fig8.py [--seeds N]`` runs every reading of the PSO equations through the
product's :func:`boom_planner.pso.minimise` with the product's Eq. 14 fitness
(``Planner.fitness``, ``config/paper_sim.yaml``'s balanced profile), from the paper's uniform
initial swarm (no warm start, no early stop, no refinement), seed ``k`` of every reading from
the same initial swarm, on Section 5 (start [0, 60, 150, 150, 162, 150] deg, goal (30, 0, 20) m,
no obstacles) and among Fig. 7's two boxes (``config/scenes/two_boxes.yaml``).  It writes
``bench/fig8.md``, ``bench/fig8.json`` and the convergence plots ``bench/convergence_section5.png``
and ``bench/convergence_two_boxes.png`` (the figure ``boom-plan --convergence`` draws).

It also runs an ablation of Eq. 14 (the shipped reading against the standard PSO with the
fitness's terms switched on one at a time), which says which term decides the comparison.

Paired tests, one-sided (the improved PSO ends lower): the Wilcoxon signed-rank test, exact
on the ranks of the differences (zero differences dropped, tied ranks averaged), and the sign
test; both with ``math``/``numpy`` alone.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from boom_planner.config import PlannerConfig, load_config
from boom_planner.planner import Planner
from boom_planner.plotting import GOAL_BASIN, draw_convergence, improved_label
from boom_planner.pso import minimise
from boom_planner.scene import Scene, load_scene

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PAPER_SIM = ROOT / "config" / "paper_sim.yaml"
TWO_BOXES = ROOT / "config" / "scenes" / "two_boxes.yaml"
SECTION5_START_DEG = (0.0, 60.0, 150.0, 150.0, 162.0, 150.0)
SECTION5_GOAL = (30.0, 0.0, 20.0)
#: Paired seeds per reading and case (``--seeds``).
SEEDS = 100
#: "Converged": within this share of the best fitness known on the case.
WITHIN = 0.01
#: A run "reaches the goal" when its best configuration puts the outlet this close (m).
REACHED = 1e-3
#: A run ends in the goal's basin when its outlet error is below this (m); the other basin on
#: Section 5 is the boom slewed to +-180 deg, arm 1 flat, arm 2 folded back: 10.5 m short.
BASIN = GOAL_BASIN
#: Iteration at which the early lead is read.
EARLY = 50
#: The lead that Fig. 8 claims counts as reproduced below this one-sided p.
ALPHA = 0.05


@dataclass(frozen=True)
class Reading:
    """One reading of the PSO equations: the algorithm, Eq. 5's schedule and Eq. 7's form."""

    label: str
    algorithm: str
    inertia_schedule: str
    eq7_reading: str


READINGS: dict[str, Reading] = {
    "standard": Reading("standard PSO, Eq. 4", "standard", "paper", "times_c"),
    "paper_times_c": Reading("improved: Eq. 5 as printed cos(t/Tmax), Eq. 7 factor x c1, c2",
                             "improved", "paper", "times_c"),
    "paper_instead_of_c": Reading("improved: Eq. 5 as printed, Eq. 7 factor in place of c1, c2",
                                  "improved", "paper", "instead_of_c"),
    "half_cosine_instead_of_c": Reading("improved: Eq. 5 cos(pi t/Tmax), Eq. 7 factor in place "
                                        "of c1, c2", "improved", "half_cosine", "instead_of_c"),
    "half_cosine_times_c": Reading("improved: Eq. 5 cos(pi t/Tmax), Eq. 7 factor x c1, c2",
                                   "improved", "half_cosine", "times_c"),
    "paper_literal": Reading("improved: Eq. 5 as printed, Eq. 7 literally (degrees, no c1, c2)",
                             "improved", "paper", "literal"),
}


@dataclass(frozen=True)
class Case:
    """One Fig. 8 case: a boom, a start, a goal and an optional scene."""

    name: str
    description: str
    scene_path: Path | None


CASES = (Case("section5", "Section 5, no obstacles", None),
         Case("two_boxes", "Fig. 7's two boxes", TWO_BOXES))

#: Eq. 14 switched on term by term: name -> which alpha of [f1, f2, f3, f4] stay on.
ABLATION: dict[str, tuple[bool, bool, bool, bool]] = {
    "P_error only (Eq. 13)": (False, False, False, False),
    "P_error + a1 f1 (Eq. 8 energy)": (True, False, False, False),
    "P_error + a2 f2 (Eq. 9-10 flexibility)": (False, True, False, False),
    "P_error + a3 f3 (Eq. 11 tilt)": (False, False, True, False),
    "P_error + a4 f4 (Eq. 12 obstacles)": (False, False, False, True),
    "Eq. 14 as shipped": (True, True, True, True),
}


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def settings_for(config: PlannerConfig, reading: Reading):
    return replace(config.pso, algorithm=reading.algorithm,
                   inertia_schedule=reading.inertia_schedule, eq7_reading=reading.eq7_reading,
                   stall_iterations=0)


def swarm_runs(planner: Planner, config: PlannerConfig, reading: Reading, seeds: int
               ) -> dict[str, np.ndarray]:
    """Best-fitness histories ``(seeds, Tmax + 1)`` and each run's final outlet error (m)."""
    start, goal = np.deg2rad(SECTION5_START_DEG), np.array(SECTION5_GOAL)
    settings = settings_for(config, reading)
    histories, errors = [], []
    for seed in range(seeds):
        fitness = planner.fitness(start, goal)
        result = minimise(fitness, planner.boom.joint_min, planner.boom.joint_max, settings,
                          np.random.default_rng(seed))
        histories.append(result.history)
        errors.append(float(fitness.evaluate(result.x).position_error[0]))
    return {"history": np.vstack(histories), "error": np.array(errors)}


def ranks(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n, ties sharing their average rank."""
    order = np.argsort(values, kind="stable")
    sorted_values = values[order]
    out = np.empty(values.size)
    i = 0
    while i < values.size:
        j = i
        while j + 1 < values.size and sorted_values[j + 1] == sorted_values[i]:
            j += 1
        out[order[i:j + 1]] = (i + j) / 2.0 + 1.0
        i = j + 1
    return out


def wilcoxon_lower(a: np.ndarray, b: np.ndarray) -> float:
    """One-sided p of the Wilcoxon signed-rank test that ``a`` is lower than ``b`` (paired).

    The null distribution of W+ (sum of the ranks of ``b - a > 0``) is exact for the observed
    ranks: every sign equally likely, counted over the doubled (integer) ranks.
    """
    d = np.asarray(b, float) - np.asarray(a, float)
    d = d[d != 0.0]
    if d.size == 0:
        return 1.0
    doubled = np.rint(2.0 * ranks(np.abs(d))).astype(int)
    observed = int(doubled[d > 0].sum())
    dist = np.zeros(int(doubled.sum()) + 1)
    dist[0] = 1.0
    for r in doubled:
        dist = 0.5 * (dist + np.concatenate((np.zeros(r), dist[:-r])))
    return float(dist[observed:].sum())


def sign_lower(a: np.ndarray, b: np.ndarray) -> float:
    """One-sided p of the sign test that ``a`` is lower than ``b`` (paired, ties dropped)."""
    wins = int(np.sum(np.asarray(a) < np.asarray(b)))
    n = wins + int(np.sum(np.asarray(a) > np.asarray(b)))
    return sum(math.comb(n, k) for k in range(wins, n + 1)) / 2.0 ** n if n else 1.0


def iterations_to(history: np.ndarray, target: float | np.ndarray) -> np.ndarray:
    """First iteration of each run whose best fitness is within :data:`WITHIN` of ``target``
    (one value, or one per run; -1 when never)."""
    target = np.broadcast_to(np.asarray(target, float), history.shape[:1])[:, None]
    hit = history <= target + WITHIN * np.abs(target)
    return np.where(hit.any(axis=1), hit.argmax(axis=1), -1)


def summary(runs: dict[str, np.ndarray], best_known: float) -> dict[str, Any]:
    final = runs["history"][:, -1]
    reach = iterations_to(runs["history"], best_known)
    reached = reach[reach >= 0]
    own = iterations_to(runs["history"], final)
    return {
        "final_median": float(np.median(final)),
        "final_iqr": [float(np.percentile(final, 25)), float(np.percentile(final, 75))],
        "final_min": float(final.min()),
        "median_at_early": float(np.median(runs["history"][:, EARLY])),
        "share_within_1mm": float(np.mean(runs["error"] <= REACHED)),
        "share_in_goal_basin": float(np.mean(runs["error"] < BASIN)),
        "share_reaching_best_known": float(reached.size / reach.size),
        "iterations_to_best_known_median": float(np.median(reached)) if reached.size else None,
        "iterations_to_own_final_median": float(np.median(own)),
    }


def paired(improved: dict[str, np.ndarray], standard: dict[str, np.ndarray]
           ) -> dict[str, float]:
    """Paired comparison of the final fitness over all seeds, and over the seeds on which both
    runs end in the goal's basin (how well each converges once the basin is the same)."""
    a, b = improved["history"][:, -1], standard["history"][:, -1]
    basin_a, basin_b = improved["error"] < BASIN, standard["error"] < BASIN
    same = basin_a & basin_b
    return {"seeds_only_improved_in_basin": int(np.sum(basin_a & ~basin_b)),
            "seeds_only_standard_in_basin": int(np.sum(basin_b & ~basin_a)),
            "sign_p_improved_fewer_in_basin": sign_lower(basin_a, basin_b),
            "improved_better_share": float(np.mean(a < b)),
            "wilcoxon_p_improved_lower": wilcoxon_lower(a, b),
            "wilcoxon_p_improved_higher": wilcoxon_lower(b, a),
            "sign_p_improved_lower": sign_lower(a, b),
            "seeds_both_in_goal_basin": int(same.sum()),
            "improved_better_share_in_basin": float(np.mean(a[same] < b[same])) if same.any()
            else 0.0,
            "wilcoxon_p_improved_lower_in_basin": wilcoxon_lower(a[same], b[same]),
            "wilcoxon_p_improved_higher_in_basin": wilcoxon_lower(b[same], a[same])}


def readings_on(case: Case, config: PlannerConfig, scene: Scene, seeds: int
                ) -> tuple[dict[str, Any], dict[str, dict[str, np.ndarray]]]:
    planner = Planner(config, scene)
    runs = {}
    for name, reading in READINGS.items():
        began = time.perf_counter()
        runs[name] = swarm_runs(planner, config, reading, seeds)
        log(f"  {case.name} {name}: median final {np.median(runs[name]['history'][:, -1]):.4g}"
            f" ({time.perf_counter() - began:.0f} s)")
    best_known = min(float(r["history"][:, -1].min()) for r in runs.values())
    out: dict[str, Any] = {"best_known": best_known, "readings": {}}
    for name, r in runs.items():
        entry = summary(r, best_known)
        if name != "standard":
            entry["paired_vs_standard"] = paired(r, runs["standard"])
        entry["per_seed"] = {"final": [round(float(v), 6) for v in r["history"][:, -1]],
                             "error_m": [round(float(v), 6) for v in r["error"]]}
        out["readings"][name] = entry
    return out, runs


def ablation_on(config: PlannerConfig, scene: Scene, shipped: Reading, seeds: int,
                with_obstacles: bool) -> dict[str, Any]:
    """The shipped improved reading against the standard PSO with Eq. 14's terms one by one."""
    full = config.weights
    out = {}
    for name, on in ABLATION.items():
        if on[3] and not any(on[:3]) and not with_obstacles:
            continue
        alphas = [a if keep else 0.0 for a, keep in
                  zip((full.energy, full.flexibility, full.tilt, full.obstacle), on)]
        weights = replace(full, energy=alphas[0], flexibility=alphas[1], tilt=alphas[2],
                          obstacle=alphas[3])
        cfg = replace(config, weights=weights)
        planner = Planner(cfg, scene)
        runs = {key: swarm_runs(planner, cfg, reading, seeds)
                for key, reading in (("improved", shipped), ("standard", READINGS["standard"]))}
        out[name] = {"alphas": alphas,
                     "final_median": {k: float(np.median(v["history"][:, -1]))
                                      for k, v in runs.items()},
                     "share_within_1mm": {k: float(np.mean(v["error"] <= REACHED))
                                          for k, v in runs.items()},
                     "share_in_goal_basin": {k: float(np.mean(v["error"] < BASIN))
                                             for k, v in runs.items()},
                     **paired(runs["improved"], runs["standard"])}
        log(f"  ablation {name}: {out[name]['final_median']}")
    return out


def _f(value: float | None, digits: int = 4) -> str:
    return "–" if value is None else f"{value:.{digits}g}"


def _p(value: float) -> str:
    return f"{value:.2g}" if value >= 1e-3 else f"{value:.1e}"


def reproduces(result: dict[str, Any], name: str) -> bool:
    """Fig. 8's claim for one reading: ahead at the end on Section 5 (one-sided p <
    :data:`ALPHA`) and not behind among the boxes (median not higher, no significant loss)."""
    s5 = result["cases"]["section5"]["readings"][name]["paired_vs_standard"]
    boxes = result["cases"]["two_boxes"]["readings"]
    not_behind = (boxes[name]["final_median"] <= boxes["standard"]["final_median"]
                  and boxes[name]["paired_vs_standard"]["wilcoxon_p_improved_higher"] >= ALPHA)
    return s5["wilcoxon_p_improved_lower"] < ALPHA and not_behind


def _paired_cells(p: dict[str, float]) -> str:
    return (f"{p['seeds_only_improved_in_basin']} / {p['seeds_only_standard_in_basin']}, "
            f"p {_p(p['sign_p_improved_fewer_in_basin'])} | "
            f"{100 * p['improved_better_share']:.0f} % | {_p(p['wilcoxon_p_improved_lower'])} "
            f"({_p(p['wilcoxon_p_improved_higher'])}) | {_p(p['sign_p_improved_lower'])} | "
            f"{p['seeds_both_in_goal_basin']}: {100 * p['improved_better_share_in_basin']:.0f} % "
            f"| {_p(p['wilcoxon_p_improved_lower_in_basin'])} "
            f"({_p(p['wilcoxon_p_improved_higher_in_basin'])}) |")


def markdown(result: dict[str, Any]) -> str:
    shipped = result["shipped_reading"]
    improved = [n for n in READINGS if n != "standard"]
    winners = [n for n in improved if reproduces(result, n)]
    lines = ["# Fig. 8: improved against standard PSO, the product's swarm and fitness", "",
             f"Generated by `python bench/fig8.py --seeds {result['seeds']}` on "
             f"{result['date']}, commit `{result['commit']}`, in {result['wall_time_s']:.0f} s.",
             "",
             "Every reading runs `boom_planner.pso.minimise` with the product's Eq. 14 fitness "
             "(`Planner.fitness`, `config/paper_sim.yaml`, balanced profile, α = "
             f"{result['alphas']}), N = 40, Tmax = 150, w0 = 0.729, c1 = c2 = 1.49, from the "
             "paper's uniform initial swarm (no warm start, no early stop, no refinement); "
             f"seed k of every reading starts from the same swarm ({result['seeds']} paired "
             "seeds).  Section 5: start [0, 60, 150, 150, 162, 150]°, goal (30, 0, 20) m.  "
             f"Shipped default: `{shipped}` (see `boom_planner/pso.py`).", "",
             "**Fig. 8 reproduced** (improved ahead at the end on Section 5, one-sided paired "
             f"Wilcoxon p < {ALPHA}, and not behind among the boxes: median not higher, "
             f"p(improved higher) ≥ {ALPHA}) **by: "
             f"{', '.join(f'`{n}`' for n in winners) if winners else 'no reading'}.**", "",
             "How to read it: a run's final fitness is bimodal.  It ends either in the goal's "
             "basin or in the second basin of Eq. 13's outlet error, about half of the runs for "
             "every reading and every subset of Eq. 14's terms (ablation below).  A seed on "
             "which only one variant reaches the goal's basin decides that pair by about 10, so "
             "the final medians and the paired tests over all seeds measure how often each "
             "variant finds the goal's basin (column *basin: only improved / only standard*); "
             "the *both in basin* columns measure how far each converges once the basin is the "
             "same, Fig. 8's claim proper.  The swarm alone, from a uniform swarm, hardly "
             "ever gets within 1 % of the best fitness known (on Section 5 the planner's warm "
             "start, the damped-least-squares solution nearest the start, scores 0.1522 before "
             "any iteration), which is why the planner warm-starts the swarm and refines its "
             "result.", "",
             "Columns: final best fitness (median, inter-quartile range); median at iteration "
             f"{EARLY}; share of runs ending in the goal's basin (outlet within {BASIN:g} m; the "
             "other basin is the boom slewed to ±180°, arm 1 flat, arm 2 folded back, 10.5 m "
             "short) and within 1 mm; share of runs within 1 % of the best fitness known on the "
             "case (the lowest any run here ended at) and their median iterations to get there; "
             "median iterations to within 1 % of the run's own final value.  Against the "
             "standard PSO on the same seeds: on how many seeds only the reading / only the "
             "standard PSO ends in the goal's basin, with the sign-test p that the reading "
             "ends there less often; share of seeds where the reading ends lower, "
             "one-sided Wilcoxon signed-rank p that it ends lower (in brackets: higher), "
             "sign-test p (lower); then the same over the seeds on which both runs end in the "
             "goal's basin (count: share lower, Wilcoxon p).", ""]
    header = ("| reading | final median | final IQR | median at it. 50 | goal's basin | ≤ 1 mm | "
              "within 1 % of best / its. | its. to own final | basin: only improved / only "
              "standard | better than standard | "
              "Wilcoxon p lower (higher) | sign p | both in basin: better | in basin: Wilcoxon "
              "p lower (higher) |")
    for case in CASES:
        c = result["cases"][case.name]
        lines += [f"## {case.description} (best known fitness {c['best_known']:.4g})", "",
                  f"![Fig. 8, {case.description}](convergence_{case.name}.png)", "",
                  header, "|---" * 14 + "|"]
        for name, r in c["readings"].items():
            label = READINGS[name].label + (" **(default)**" if name == shipped else "")
            row = (f"| {label} | {_f(r['final_median'])} | {_f(r['final_iqr'][0])}–"
                   f"{_f(r['final_iqr'][1])} | {_f(r['median_at_early'])} | "
                   f"{100 * r['share_in_goal_basin']:.0f} % | "
                   f"{100 * r['share_within_1mm']:.0f} % | "
                   f"{100 * r['share_reaching_best_known']:.0f} % / "
                   f"{_f(r['iterations_to_best_known_median'], 3)} | "
                   f"{_f(r['iterations_to_own_final_median'], 3)} |")
            row += (" " + _paired_cells(r["paired_vs_standard"]) if "paired_vs_standard" in r
                    else " – | – | – | – | – | – |")
            lines.append(row)
        lines.append("")
    lines += ["## Which term of Eq. 14 decides it", "",
              f"The default reading (`{shipped}`) against the standard PSO, same seeds, with "
              "only some of Eq. 14's terms switched on (the others' α set to 0; a broken "
              "clearance or crossed arms stay infeasible throughout).", "",
              "| case | fitness | final median improved / standard | goal's basin improved / "
              "standard | ≤ 1 mm improved / standard | basin: only improved / only standard | "
              "better than standard | Wilcoxon p lower "
              "(higher) | sign p | both in basin: better | in basin: Wilcoxon p lower (higher) |",
              "|---" * 11 + "|"]
    for case in CASES:
        for name, a in result["ablation"][case.name].items():
            lines.append(f"| {case.name} | {name} | {_f(a['final_median']['improved'])} / "
                         f"{_f(a['final_median']['standard'])} | "
                         f"{100 * a['share_in_goal_basin']['improved']:.0f} % / "
                         f"{100 * a['share_in_goal_basin']['standard']:.0f} % | "
                         f"{100 * a['share_within_1mm']['improved']:.0f} % / "
                         f"{100 * a['share_within_1mm']['standard']:.0f} % | "
                         + _paired_cells(a))
    return "\n".join(lines) + "\n"


def commit() -> str:
    import subprocess
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, check=True)
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=SEEDS, help=f"paired seeds (default "
                        f"{SEEDS}; at least 30 for the report)")
    parser.add_argument("--out", type=Path, default=HERE / "fig8.json")
    parser.add_argument("--markdown", type=Path, default=HERE / "fig8.md")
    parser.add_argument("--plots", type=Path, default=HERE,
                        help="directory of the convergence PNGs")
    parser.add_argument("--markdown-only", action="store_true",
                        help="rewrite --markdown from an earlier run's --out JSON, run nothing")
    args = parser.parse_args(argv)
    if args.markdown_only:
        args.markdown.write_text(markdown(json.loads(args.out.read_text())))
        return 0
    if args.seeds < 1:
        parser.error("--seeds must be at least 1")
    began = time.perf_counter()
    config = load_config(PAPER_SIM)
    shipped_settings = config.pso
    shipped = next(name for name, r in READINGS.items() if r.algorithm == "improved"
                   and r.inertia_schedule == shipped_settings.inertia_schedule
                   and r.eq7_reading == shipped_settings.eq7_reading)
    result: dict[str, Any] = {"seeds": args.seeds, "shipped_reading": shipped,
                              "alphas": [config.weights.energy, config.weights.flexibility,
                                         config.weights.tilt, config.weights.obstacle],
                              "cases": {}, "ablation": {}}
    for case in CASES:
        scene = (load_scene(case.scene_path, config.collision.default_clearance,
                            config.collision.power_line_rule) if case.scene_path else Scene())
        log(case.description)
        result["cases"][case.name], runs = readings_on(case, config, scene, args.seeds)
        both = (runs[shipped]["error"] < BASIN) & (runs["standard"]["error"] < BASIN)
        histories = {name: r["history"] for name, r in runs.items()}
        draw_convergence({improved_label(config.pso): histories[shipped],
                          "standard PSO (Eq. 4)": histories["standard"]},
                         args.plots / f"convergence_{case.name}.png",
                         title=f"Fig. 8, {case.description}", same_basin=both)
        result["ablation"][case.name] = ablation_on(config, scene, READINGS[shipped],
                                                    args.seeds, case.scene_path is not None)
    result["date"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    result["commit"] = commit()
    result["wall_time_s"] = time.perf_counter() - began
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    args.markdown.write_text(markdown(result))
    log(f"wrote {args.out} and {args.markdown}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
