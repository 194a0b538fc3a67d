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

"""Statistics of the records and the Markdown report (``bench/results.md``)."""

from __future__ import annotations

import math
import platform
import subprocess
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from solvers import Record

#: Column "within 10 mm": the tolerance the issue quotes the peers at.
LOOSE_TOLERANCE = 0.01
#: Solver display names, in table order.
SOLVER_NAMES = {
    "improved": "ours, improved PSO (shipped: Eq. 5 as printed)",
    "improved_half_cosine": "ours, improved PSO (Eq. 5 half-cosine)",
    "standard": "ours, standard PSO (Eq. 4)",
    "improved_energy": "ours, improved PSO, energy profile (Fig. 4)",
    "pyswarms": "pyswarms GlobalBestPSO",
    "slsqp": "scipy SLSQP",
    "ikpy": "ikpy",
}


def machine() -> dict[str, Any]:
    """CPU model, cores, versions, date and commit of the run (call it when the run starts)."""
    import fcl  # noqa: F401  (version via metadata)
    from importlib.metadata import version
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=False).stdout.strip()
    except OSError:
        commit = ""
    import os
    versions = {name: version(name) for name in
                ("numpy", "scipy", "python-fcl", "pyswarms", "ikpy")}
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            **versions, "platform": platform.platform(),
            "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"), "commit": commit}


def _pct(values: np.ndarray, q: float) -> float:
    return float(np.percentile(values, q)) if values.size else math.nan


def summarise(records: list[Record]) -> dict[str, Any]:
    """Success rates, error, time, energy and clearance statistics of one solver on one set."""
    success = np.array([r.success for r in records])
    errors = np.array([r.error for r in records])
    times = np.array([r.time for r in records]) * 1e3
    answered = np.isfinite(errors)
    loose = np.array([r.error <= LOOSE_TOLERANCE and r.in_limits and r.collision_free
                      for r in records])
    collides = np.array([not r.collision_free for r in records])[answered]
    energy = np.array([r.energy for r, ok in zip(records, success) if ok])
    oil = np.array([r.oil_litres for r, ok in zip(records, success) if ok])
    clearance = np.array([r.min_clearance for r, ok in zip(records, success)
                          if ok and r.min_clearance is not None], dtype=float)
    finite = errors[answered] * 1e3
    return {
        "n": len(records),
        "success": float(success.mean()),
        "success_10mm": float(loose.mean()),
        "path_collides": float(collides.mean()) if collides.size else math.nan,
        "error_mm": {"median": _pct(finite, 50), "p95": _pct(finite, 95),
                     "max": float(finite.max()) if finite.size else math.nan},
        "time_ms": {"median": _pct(times, 50), "p95": _pct(times, 95),
                    "max": float(times.max()) if times.size else math.nan},
        "energy_eq8": _pct(energy, 50),
        "oil_litres": _pct(oil, 50),
        "min_clearance_m": {"median": _pct(clearance, 50),
                            "min": float(clearance.min()) if clearance.size else math.nan},
    }


def paired_energy(a: list[Record], b: list[Record]) -> dict[str, Any]:
    """Median Eq. 8 energy and oil of two solvers on the goals both solve."""
    both = [(x, y) for x, y in zip(a, b) if x.success and y.success]
    ea = np.array([x.energy for x, _ in both])
    eb = np.array([y.energy for _, y in both])
    oa = np.array([x.oil_litres for x, _ in both])
    ob = np.array([y.oil_litres for _, y in both])
    return {"goals": len(both), "energy": [_pct(ea, 50), _pct(eb, 50)],
            "oil_litres": [_pct(oa, 50), _pct(ob, 50)],
            "share_lower_or_equal": float(np.mean(ea <= eb + 1e-6)) if both else math.nan}


def _f(value: float, digits: int = 1) -> str:
    return "–" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def results_table(summary: dict[str, dict[str, Any]], descriptions: dict[str, str]) -> list[str]:
    """One Markdown table per goal set, one row per solver."""
    lines: list[str] = []
    for set_name, solvers in summary.items():
        lines += ["", f"### `{set_name}`: {descriptions[set_name]}", "",
                  "| solver | cases | success (≤1 mm, limits, path free) | ≤10 mm | "
                  "path collides | error median / p95 / max (mm) | time median / p95 (ms) | "
                  "energy Eq. 8 (rad) | oil (L) | min clearance median / min (m) |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for solver, s in solvers.items():
            e, t, c = s["error_mm"], s["time_ms"], s["min_clearance_m"]
            lines.append(
                f"| {SOLVER_NAMES[solver]} | {s['n']} | {100 * s['success']:.1f} % | "
                f"{100 * s['success_10mm']:.1f} % | {_f(100 * s['path_collides'])} % | "
                f"{e['median']:.2g} / {e['p95']:.2g} / {e['max']:.2g} | "
                f"{_f(t['median'])} / {_f(t['p95'])} | {_f(s['energy_eq8'], 3)} | "
                f"{_f(s['oil_litres'])} | {_f(c['median'], 2)} / {_f(c['min'], 2)} |")
    return lines


def kinds(records: dict[str, dict[str, list[Record]]], hard_kinds: dict[str, Any],
          shipped: tuple[str, ...]) -> dict[str, dict[str, Any]]:
    """Per hard-scene kind (sets named ``kind/scene``) and for the shipped scenes pooled: each
    solver's summary, ours also split by start (transport pose or opened boom)."""
    groups = {kind: [s for s in records if s.split("/")[0] == kind] for kind in hard_kinds}
    groups["shipped scenes"] = [s for s in shipped if s in records]
    out: dict[str, dict[str, Any]] = {}
    for kind, names in groups.items():
        if not names:
            continue
        solvers = sorted({solver for n in names for solver in records[n]},
                         key=list(SOLVER_NAMES).index)
        out[kind] = {"description": hard_kinds[kind][0] if kind in hard_kinds else
                     ", ".join(names), "scenes": len(names),
                     "solvers": {solver: summarise([r for n in names
                                                    for r in records[n].get(solver, [])])
                                 for solver in solvers}}
    return out


def kind_table(kinds: dict[str, dict[str, Any]]) -> list[str]:
    """One row per (kind, solver): solved, median / p95 / slowest plan time."""
    lines = ["| kind | solver | goals | solved (≤1 mm, limits, path free) | path collides | "
             "time median / p95 / slowest (ms) |", "|---|---|---|---|---|---|"]
    for kind, k in kinds.items():
        for solver, s in k["solvers"].items():
            t = s["time_ms"]
            lines.append(f"| {kind}: {k['description']} ({k['scenes']} scenes) | "
                         f"{SOLVER_NAMES[solver]} | {s['n']} | {100 * s['success']:.1f} % | "
                         f"{_f(100 * s['path_collides'])} % | {_f(t['median'])} / "
                         f"{_f(t['p95'])} / {_f(t['max'], 0)} |")
    return lines


def profile_table(profile: dict[str, Any]) -> list[str]:
    """Per-phase totals, then the rows above 1 % of the plan time."""
    total = profile["ms_per_plan"]
    phases: dict[str, float] = {}
    kinds: dict[str, float] = {}
    for row in profile["rows"]:
        phases[row["phase"]] = phases.get(row["phase"], 0.0) + row["ms_per_plan"]
        kinds[row["kind"]] = kinds.get(row["kind"], 0.0) + row["ms_per_plan"]
    lines = [f"{profile['plans']} plans, {total:.1f} ms per plan on average.", "",
             "| phase | ms / plan | share | | kind of work | ms / plan | share |",
             "|---|---|---|---|---|---|---|"]
    by_phase = sorted(phases.items(), key=lambda kv: -kv[1])
    by_kind = sorted(kinds.items(), key=lambda kv: -kv[1])
    for i in range(max(len(by_phase), len(by_kind))):
        left = (f"{by_phase[i][0]} | {by_phase[i][1]:.1f} | {100 * by_phase[i][1] / total:.0f} %"
                if i < len(by_phase) else " | | ")
        right = (f"{by_kind[i][0]} | {by_kind[i][1]:.1f} | {100 * by_kind[i][1] / total:.0f} %"
                 if i < len(by_kind) else " | | ")
        lines.append(f"| {left} | | {right} |")
    lines += ["", "Largest (phase, kind) cells:", "",
              "| phase | kind | ms / plan | share | calls / plan |", "|---|---|---|---|---|"]
    for row in profile["rows"]:
        if row["share"] >= 0.01:
            lines.append(f"| {row['phase']} | {row['kind']} | {row['ms_per_plan']:.1f} | "
                         f"{100 * row['share']:.0f} % | {row['calls_per_plan']:.0f} |")
    return lines
