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

"""Invariants every planned trajectory must hold, checked on a session's outputs.

For each ``OK`` plan status (in order) and the ``/boom/joint_trajectory`` published for it (the
planner publishes one trajectory per OK status, in the same order), with the goal the status
names (``goal_stamp``) and the obstacles the planner had when that goal arrived (the scene file
plus the ``/boom/obstacles`` markers received before the goal, converted by the planner node's
own :func:`~boom_planner.ros.messages.update_markers`):

* joint names are the boom's, points finite, ``time_from_start`` increasing;
* every position within the joint limits, every velocity within ``trajectory.max_velocity``;
* collision-free: :meth:`CollisionModel.verify` over the points and the straight legs between
  them, sampled at ``trajectory.check_step`` (as the planner checks its paths);
* the outlet of the final point within ``goal_tolerance`` (1 cm) of the goal.

Statuses that name their trajectory (``trajectory_stamp``) are paired with it by that stamp;
a trajectory no goal's status names (a jog tick, a braking) holds all but the last invariant,
in the scene of every obstacle received.

A bag that recorded trajectories but no plan statuses (``ros2 bag record /boom/goal
/joint_states /boom/joint_trajectory``) pairs each trajectory with the last goal recorded before
it instead (``trajectory_stamps``: the bag times of the trajectories).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus

from boom_planner.collision import CollisionModel
from boom_planner.config import PlannerConfig
from boom_planner.kinematics import outlet
from boom_planner.planner import LIMIT_TOLERANCE
from boom_planner.ros.messages import marker_obstacles, stamp_text, update_markers
from boom_planner.scene import Scene
from boom_planner.trajectory import check_samples

from .compare import Difference, status_values
from .session import Event

TRAJECTORY = "/boom/joint_trajectory"
#: Default distance (m) the final outlet may be from its goal.
GOAL_TOLERANCE = 0.01


def goal_scenes(inputs: Sequence[Event], file_scene: Scene, frame_id: str,
                default_clearance: float) -> dict[str, list[tuple[np.ndarray, Scene]]]:
    """``{goal_stamp: [(goal xyz, scene when it arrived), ...]}`` in recorded order."""
    markers: dict = {}
    goals: dict[str, list[tuple[np.ndarray, Scene]]] = {}
    for event in inputs:
        if event.topic == "/boom/obstacles":
            markers, _, _ = update_markers(markers, event.msg, frame_id, default_clearance)
        elif event.topic == "/boom/goal":
            point = event.msg.point
            goals.setdefault(stamp_text(event.msg.header.stamp), []).append(
                (np.array([point.x, point.y, point.z]),
                 file_scene.merged(marker_obstacles(markers, default_clearance))))
    return goals


def check_invariants(inputs: Sequence[Event], outputs: dict[str, Sequence[Any]],
                     config: PlannerConfig, file_scene: Scene, frame_id: str,
                     goal_tolerance: float = GOAL_TOLERANCE,
                     trajectory_stamps: Sequence[int] | None = None) -> list[Difference]:
    """Every broken invariant of the trajectories in ``outputs`` (``{topic: [msg, ...]}``); with
    ``trajectory_stamps``, trajectories are paired with goals by time, not by plan status."""
    goals = goal_scenes(inputs, file_scene, frame_id, config.collision.default_clearance)
    trajectories = list(outputs.get(TRAJECTORY, ()))
    findings: list[Difference] = []
    if trajectory_stamps is not None:
        stamps = [_goal_before(inputs, t) for t in trajectory_stamps]
    else:
        planned = [status_values(s) for s in outputs.get("/boom/plan_status", ())
                   if s.level == DiagnosticStatus.OK and any(kv.key == "goal_stamp"
                                                             for kv in s.values)]
        named = {v["trajectory_stamp"]: v["goal_stamp"] for v in planned
                 if "trajectory_stamp" in v}
        if len(named) == len(planned):
            stamps = [named.get(stamp_text(t.header.stamp)) for t in trajectories]
            published = {stamp_text(t.header.stamp) for t in trajectories}
            for v in planned:
                if v["trajectory_stamp"] not in published:
                    findings.append(Difference(TRAJECTORY, None, (
                        f"no trajectory stamped {v['trajectory_stamp']} for the plan of goal "
                        f"{v['goal_stamp']}")))
        else:
            stamps = [v.get("goal_stamp", "") for v in planned]
            if len(planned) != len(trajectories):
                findings.append(Difference(TRAJECTORY, None, f"{len(trajectories)} trajectories "
                                                             f"for {len(planned)} OK plan "
                                                             f"status(es)"))
    everything = file_scene.merged(marker_obstacles(
        _all_markers(inputs, frame_id, config.collision.default_clearance),
        config.collision.default_clearance))
    for i, (stamp, trajectory) in enumerate(zip(stamps, trajectories)):
        if stamp is None:       # no goal's: a jog tick or a braking
            problem = trajectory_problem(trajectory, None, config, everything, goal_tolerance)
            if problem:
                findings.append(Difference(TRAJECTORY, i, f"no goal's (jog): {problem}"))
            continue
        matches = goals.get(stamp)
        if not matches:
            findings.append(Difference(TRAJECTORY, i, f"planned for goal stamp {stamp!r}, "
                                                      f"which is not in the inputs"))
            continue
        goal, scene = matches.pop(0)
        problem = trajectory_problem(trajectory, goal, config, scene, goal_tolerance)
        if problem:
            findings.append(Difference(TRAJECTORY, i, f"goal ({goal[0]:g}, {goal[1]:g}, "
                                                      f"{goal[2]:g}): {problem}"))
    return findings


def _all_markers(inputs: Sequence[Event], frame_id: str, default_clearance: float) -> dict:
    markers: dict = {}
    for event in inputs:
        if event.topic == "/boom/obstacles":
            markers, _, _ = update_markers(markers, event.msg, frame_id, default_clearance)
    return markers


def _goal_before(inputs: Sequence[Event], stamp: int) -> str:
    """The header stamp key of the last goal recorded before bag time ``stamp`` ('' if none)."""
    before = [e for e in inputs if e.topic == "/boom/goal" and e.stamp <= stamp]
    return stamp_text(before[-1].msg.header.stamp) if before else ""


def trajectory_problem(msg: Any, goal: np.ndarray | None, config: PlannerConfig, scene: Scene,
                       goal_tolerance: float) -> str:
    """The first invariant ``msg`` (a JointTrajectory) breaks, or '' (no goal: not the last)."""
    boom = config.boom
    if list(msg.joint_names) != list(boom.joint_names):
        return f"joint names {list(msg.joint_names)} are not the boom's"
    if not msg.points:
        return "no points"
    try:
        q = np.array([p.positions for p in msg.points], dtype=float)
        qd = np.array([p.velocities for p in msg.points], dtype=float)
    except ValueError:
        return "points of different lengths"
    if q.shape[1:] != (boom.n_joints,) or qd.shape != q.shape:
        return f"points need {boom.n_joints} positions and velocities"
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
        return "a non-finite position or velocity"
    t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points])
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        return f"point {k} time_from_start {t[k]:.3f} s does not increase"
    for k, row in enumerate(q):
        for j, value in enumerate(row):
            low, high = boom.joint_min[j], boom.joint_max[j]
            if not low - LIMIT_TOLERANCE <= value <= high + LIMIT_TOLERANCE:
                return (f"point {k} {boom.joint_names[j]} at {math.degrees(value):.3f} deg is "
                        f"outside its limits [{math.degrees(low):g}, {math.degrees(high):g}]")
    limit = config.trajectory.max_velocity * (1.0 + 1e-6) + 1e-9
    over = np.argwhere(np.abs(qd) > limit)
    if over.size:
        k, j = (int(v) for v in over[0])
        return (f"point {k} {boom.joint_names[j]} at {math.degrees(qd[k, j]):.3f} deg/s is over "
                f"its {math.degrees(config.trajectory.max_velocity[j]):g} deg/s limit")
    legs = [check_samples(boom, a, b, config.trajectory.check_step)[1:]
            for a, b in zip(q[:-1], q[1:])]
    point_of = np.concatenate([[0]] + [np.full(len(leg), k + 1) for k, leg in enumerate(legs)])
    verification = CollisionModel(boom, scene, config.collision).verify(np.vstack([q[:1]] + legs))
    if not verification.collision_free:
        k = int(point_of[verification.first_violation])
        return f"not collision-free at point {k}: {verification.reason}"
    if goal is None:
        return ""
    error = float(np.linalg.norm(outlet(boom, q[-1]) - goal))
    if error > goal_tolerance:
        return f"final outlet {error:.4f} m from the goal (tolerance {goal_tolerance:g} m)"
    return ""
