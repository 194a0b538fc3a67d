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

"""Figures: the boom like the paper's Figs. 4-7 and the convergence plot of Fig. 8.

Only ``boom-plan --plot/--convergence`` and the benchmark import this module (matplotlib).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .config import PlannerConfig, PSOSettings  # noqa: E402
from .kinematics import joint_points  # noqa: E402
from .planner import Planner, PlanResult  # noqa: E402
from .pso import minimise  # noqa: E402
from .scene import Obstacle, Scene  # noqa: E402

#: Trajectory samples drawn as the swept path.
SWEPT_LINES = 25


def _obstacle_outline(obstacle: Obstacle, side: bool) -> tuple[np.ndarray, np.ndarray] | None:
    """Outline of an obstacle in the side (x-z) or top (x-y) view, grown by nothing."""
    if obstacle.kind == "ground":
        return None
    if obstacle.kind == "power_line":
        pts = np.vstack((obstacle.start, obstacle.end))
        return pts[:, 0], pts[:, 2] if side else pts[:, 1]
    if obstacle.kind == "sphere":
        a = np.linspace(0, 2 * np.pi, 60)
        c = obstacle.position
        return c[0] + obstacle.radius * np.cos(a), (c[2] if side else c[1]) + \
            obstacle.radius * np.sin(a)
    half = (obstacle.size / 2.0 if obstacle.kind == "box" else
            np.array([obstacle.radius, obstacle.radius, obstacle.length / 2.0]))
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    world = obstacle.position + (corners * half) @ obstacle.rotation.T
    u, v = world[:, 0], world[:, 2] if side else world[:, 1]
    order = np.argsort(np.arctan2(v - v.mean(), u - u.mean()))
    return np.append(u[order], u[order][0]), np.append(v[order], v[order][0])


def _draw_scene(ax: Any, scene: Scene, side: bool) -> None:
    for obstacle in scene.obstacles:
        if obstacle.kind == "ground":
            if side:
                ax.axhline(obstacle.z, color="saddlebrown", lw=1.5)
            continue
        outline = _obstacle_outline(obstacle, side)
        if outline is None:
            continue
        u, v = outline
        color = "orange" if obstacle.kind == "power_line" else "dimgray"
        ax.plot(u, v, color=color, lw=2 if obstacle.kind == "power_line" else 1)
        if obstacle.kind != "power_line":
            ax.fill(u, v, color=color, alpha=0.4)
        ax.plot(u, v, color=color, lw=8 * max(obstacle.clearance, 0.1), alpha=0.12,
                solid_capstyle="round")


def plot_plan(planner: Planner, result: PlanResult, path: Path,
              cylinders: dict[str, Any] | None = None) -> None:
    """Side and top view with obstacles, start, final configuration and swept path."""
    boom = planner.boom
    panels = 3 if cylinders else 2
    fig, axes = plt.subplots(1, panels, figsize=(6 * panels, 5.5))
    for ax, side in zip(axes[:2], (True, False)):
        _draw_scene(ax, planner.scene, side)
        if result.trajectory is not None:
            step = max(1, len(result.trajectory.q) // SWEPT_LINES)
            for q in result.trajectory.q[::step]:
                p = joint_points(boom, q)
                ax.plot(p[:, 0], p[:, 2] if side else p[:, 1], color="tab:blue", alpha=0.15)
        start = joint_points(boom, result.start)
        ax.plot(start[:, 0], start[:, 2] if side else start[:, 1], "o--", color="gray",
                label="start")
        if result.joints is not None:
            final = joint_points(boom, result.joints)
            ax.plot(final[:, 0], final[:, 2] if side else final[:, 1], "o-", color="tab:red",
                    lw=2.5, label="final")
        ax.plot(result.goal[0], result.goal[2] if side else result.goal[1], "*", ms=14,
                color="gold", markeredgecolor="k", label="goal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)" if side else "y (m)")
        ax.set_title("side view" if side else "top view")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best")
    if cylinders:
        ax = axes[2]
        t = np.asarray(cylinders["t"])
        stroke = np.asarray(cylinders["stroke_m"])
        current = np.asarray(cylinders["valve_current_ma"])
        for k in range(stroke.shape[1]):
            ax.plot(t, stroke[:, k], label=f"stroke {k + 1}")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("stroke (m)")
        twin = ax.twinx()
        for k in range(current.shape[1]):
            twin.plot(t, current[:, k], ls=":", lw=1)
        twin.set_ylabel("valve current (mA, dotted)")
        ax.legend(loc="upper left", fontsize=8)
        ax.set_title("cylinders")
    status = "reached" if result.success else "FAILED"
    error = "" if result.position_error is None else f", error {result.position_error:.2e} m"
    fig.suptitle(f"{status}{error}: {result.message}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


#: Seeds of the convergence plot: the paired runs of ``bench/fig8.py`` (>= 30).
CONVERGENCE_SEEDS = 30
#: A run ends in the goal's basin when its outlet is this close to the goal (m); the second
#: panel of Fig. 8 keeps the seeds on which both variants do (as ``bench/fig8.md``).
GOAL_BASIN = 1.0


def convergence_runs(config: PlannerConfig, scene: Scene, start: np.ndarray, goal: np.ndarray,
                     seeds: int = CONVERGENCE_SEEDS
                     ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Best fitness per iteration, ``(seeds, Tmax + 1)``, and the final outlet error (m),
    ``(seeds,)``, for the improved (``config``'s Eq. 5 and Eq. 7 readings) and the standard PSO,
    seed ``k`` of both from the same initial swarm.

    Runs the swarm alone (no early stop, no refinement) from the paper's uniform initial swarm,
    exactly as Fig. 8 compares them.  Not from the planner's warm start: that puts a particle on
    the damped-least-squares solution nearest the start, which on Section 5 neither variant
    improves on (both flat at 0.1522 from iteration 0), so it would compare nothing.
    """
    histories: dict[str, np.ndarray] = {}
    errors: dict[str, np.ndarray] = {}
    for algorithm in ("improved", "standard"):
        cfg = config.with_algorithm(algorithm)
        settings = replace(cfg.pso, stall_iterations=0)
        planner = Planner(cfg, scene)
        runs, error = [], []
        for seed in range(seeds):
            fitness = planner.fitness(start, goal)
            result = minimise(fitness, planner.boom.joint_min, planner.boom.joint_max, settings,
                              np.random.default_rng(seed))
            runs.append(result.history)
            error.append(fitness.evaluate(result.x).position_error[0])
        histories[algorithm], errors[algorithm] = np.vstack(runs), np.asarray(error)
    return histories, errors


def draw_convergence(histories: Mapping[str, np.ndarray], path: Path, title: str = "",
                     same_basin: np.ndarray | None = None) -> None:
    """Fig. 8: median best fitness against iteration with the inter-quartile band over seeds,
    one curve per entry of ``histories`` (label -> ``(seeds, iterations + 1)``).  With
    ``same_basin`` (a mask over the seeds) a second panel shows only those seeds."""
    panels = [("all seeds", slice(None))]
    if same_basin is not None:
        panels.append((f"seeds on which both end within {GOAL_BASIN:g} m of the goal", same_basin))
    fig, axes = plt.subplots(1, len(panels), figsize=(7 * len(panels), 4.5), squeeze=False)
    colors = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown")
    for ax, (panel, rows) in zip(axes[0], panels):
        for (label, h), color in zip(histories.items(), colors):
            h = h[rows]
            if h.shape[0] == 0:
                continue
            q25, med, q75 = np.percentile(h, [25, 50, 75], axis=0)
            x = np.arange(h.shape[1])
            ax.plot(x, med, color=color, label=f"{label} (median of {h.shape[0]})")
            ax.fill_between(x, q25, q75, color=color, alpha=0.2, lw=0)
        ax.set_yscale("log")
        ax.set_xlabel("iteration")
        ax.set_ylabel("best fitness (Eq. 14)")
        ax.set_title(panel)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def improved_label(settings: PSOSettings) -> str:
    """Legend of the improved PSO's curve: its readings of Eq. 5 and Eq. 7."""
    return (f"improved PSO (Eq. 5 {settings.inertia_schedule}, Eq. 7 "
            f"{settings.eq7_reading})")


def plot_convergence(config: PlannerConfig, scene: Scene, start: np.ndarray, goal: np.ndarray,
                     path: Path, seeds: int = CONVERGENCE_SEEDS) -> dict[str, np.ndarray]:
    """Fig. 8 for one start and goal (shaded: the inter-quartile band; right: the seeds on
    which both variants end in the goal's basin); returns the histories."""
    histories, errors = convergence_runs(config, scene, start, goal, seeds)
    both = (errors["improved"] < GOAL_BASIN) & (errors["standard"] < GOAL_BASIN)
    draw_convergence({improved_label(config.pso): histories["improved"],
                      "standard PSO (Eq. 4)": histories["standard"]}, path, same_basin=both)
    return histories
