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

"""Where a plan's time goes: exclusive wall time per stage, by wrapping the core's functions.

The wrappers are installed for the duration of :func:`profile_plans` only (the core is not
changed).  Each wrapped call measures its inclusive time and charges it, less the time of the
wrapped calls inside it, to its (phase, kind), so the rows add up to the plan time (the rest,
the planner's own code outside any wrapped function, is its own row).  A wrapper costs about a
microsecond per call; the core calls
these functions on whole batches, a few hundred times per plan.
"""

from __future__ import annotations

import time
from collections import defaultdict
from contextlib import contextmanager
from typing import Any, Callable, Iterator

import numpy as np

import boom_planner.collision as collision
import boom_planner.goal_pose as goal_pose
import boom_planner.kinematics as kinematics
import boom_planner.objectives as objectives
import boom_planner.path_check as path_check
import boom_planner.path_finder as path_finder
import boom_planner.path_strategies as path_strategies
import boom_planner.planner as planner_module
import boom_planner.pso as pso
import boom_planner.refine as refine
import boom_planner.trajectory as trajectory
from boom_planner.planner import Planner

from goals import Case

#: (owner, attribute, kind of work, phase it opens or None).  A call is charged to the outermost
#: open phase (the main swarm, the path search, ...) and its kind, so the table shows both where
#: in the plan and on what the time goes.  Module-level functions are patched in every module
#: that imported them by name, so calls from anywhere are charged.
TARGETS: tuple[tuple[Any, str, str, str | None], ...] = (
    (kinematics, "planar_points", "FK", None),
    (kinematics, "joint_points", "FK", None),
    (kinematics, "to_base_frame", "FK", None),
    (kinematics, "outlet_jacobian", "FK", None),
    (kinematics, "outlet", "FK", None),
    (objectives.Fitness, "evaluate", "objectives (Eq. 8-14)", None),
    (collision.CollisionModel, "obstacle_distances", "obstacle distances (numpy)", None),
    (collision.CollisionModel, "lower_bounds", "obstacle distances (numpy)", None),
    (collision.CollisionModel, "crossing_depth", "arm crossing (numpy)", None),
    (collision.CollisionModel, "fcl_distances", "FCL queries", None),
    (collision.CollisionModel, "verify", "FCL queries", None),
    (trajectory, "check_samples", "path sampling", None),
    (refine, "refine_position", "DLS / null-space steps", "refinement"),
    (refine, "descend_on_goal", "DLS / null-space steps", "refinement"),
    (goal_pose.GoalPoseSearch, "initial_swarm", "seeding", "initial swarm"),
    (pso, "minimise", "PSO update", "swarm (Eq. 14 PSO)"),
    (path_finder.PathFinder, "find", "path glue", "path check + via-points"),
    (trajectory, "time_parameterise", "timing + hydraulics", "trajectory timing"),
)
#: Modules that import the patched functions by name.
IMPORTERS = (kinematics, objectives, collision, goal_pose, path_check, path_finder,
             path_strategies, planner_module, pso, refine, trajectory)
#: Phase of work done outside every phase (the final FCL check of the chosen configuration).
NO_PHASE = "final check + glue"


class Timers:
    """Exclusive time (s) and calls per (phase, kind), with stacks for nesting."""

    def __init__(self) -> None:
        self.exclusive: dict[tuple[str, str], float] = defaultdict(float)
        self.calls: dict[tuple[str, str], int] = defaultdict(int)
        self._children: list[float] = []   # time of wrapped calls inside each open call
        self._phases: list[str] = []

    def wrap(self, kind: str, phase: str | None,
             func: Callable[..., Any]) -> Callable[..., Any]:
        """``func`` timed and charged to (outermost open phase, ``kind``)."""
        def timed(*args: Any, **kwargs: Any) -> Any:
            opens = phase is not None and not self._phases
            if opens:
                self._phases.append(phase)
            key = (self._phases[0] if self._phases else NO_PHASE, kind)
            self._children.append(0.0)
            began = time.perf_counter()
            try:
                return func(*args, **kwargs)
            finally:
                inclusive = time.perf_counter() - began
                self.exclusive[key] += inclusive - self._children.pop()
                self.calls[key] += 1
                if self._children:
                    self._children[-1] += inclusive
                if opens:
                    self._phases.pop()
        return timed


@contextmanager
def instrumented(timers: Timers) -> Iterator[None]:
    """Install the wrappers of :data:`TARGETS`; restore the originals afterwards."""
    saved: list[tuple[Any, str, Any]] = []
    try:
        for owner, name, kind, phase in TARGETS:
            original = owner.__dict__[name]
            wrapped = timers.wrap(kind, phase, original)
            saved.append((owner, name, original))
            setattr(owner, name, wrapped)
            if isinstance(owner, type):
                continue
            for module in IMPORTERS:
                if module is not owner and getattr(module, name, None) is original:
                    saved.append((module, name, original))
                    setattr(module, name, wrapped)
        yield
    finally:
        for owner, name, original in reversed(saved):
            setattr(owner, name, original)


def profile_plans(planner: Planner, cases: list[Case]) -> dict[str, Any]:
    """Plan every case under the timers; per-stage ms per plan (mean) and share of the total."""
    timers = Timers()
    total = 0.0
    with instrumented(timers):
        for case in cases:
            began = time.perf_counter()
            planner.plan(case.start, case.goal, seed=case.seed)
            total += time.perf_counter() - began
    n = max(len(cases), 1)
    rows = [{"phase": phase, "kind": kind, "ms_per_plan": 1e3 * t / n, "share": t / total,
             "calls_per_plan": timers.calls[(phase, kind)] / n}
            for (phase, kind), t in sorted(timers.exclusive.items(), key=lambda kv: -kv[1])]
    other = total - float(np.sum(list(timers.exclusive.values())))
    rows.append({"phase": NO_PHASE, "kind": "planner code", "ms_per_plan": 1e3 * other / n,
                 "share": other / total, "calls_per_plan": 0.0})
    return {"plans": len(cases), "ms_per_plan": 1e3 * total / n, "rows": rows}
