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

"""Comparing a replay's planner outputs with the recorded ones, message by message.

Messages are compared per topic in order (index ``i`` is the i-th message on that topic).  What
depends on timing, not on the plan, is left out: header stamps, the status values
``plan_time_s``, ``latency_s`` and ``trajectory_stamp``, and the age in a "joint states are stale"
message; so is the work a plan took (the status value ``evaluations``, the fitness evaluations
counted: skipping the configurations a refinement has finished changed it by 10-20 % with every
pose and trajectory bit for bit the same).  Goal ids
(the planner's goal counter) are compared relative to the first goal of each run, so that a
planner that had goals before the replay still agrees.  Numbers in trajectories must agree to
``Tolerances.value`` (relative above 1, absolute below), ``time_from_start`` to
``Tolerances.time`` seconds.

Each difference is one line: ``/boom/joint_trajectory[1]: point 4 positions[2] 0.412 vs
recorded 0.401 (diff 1.1e-02); 57 values differ``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Sequence

from .session import OUTPUTS

#: Status values that measure time, not the plan.
TIMING_VALUES = ("plan_time_s", "latency_s", "trajectory_stamp")
#: Status values that count the work a plan took, not what it decided.
WORK_VALUES = ("evaluations",)
#: Parts of status messages that measure time: "last one 0.73 s old".
TIMING_TEXT = re.compile(r"\b\d+(\.\d+)? s old\b")
#: Fields of a trajectory point compared as numbers.
POINT_FIELDS = ("positions", "velocities", "accelerations", "effort")


@dataclass(frozen=True)
class Tolerances:
    """How closely a replay must agree with its recording.

    ``value``: trajectory numbers (rad, rad/s, m, mA ...), relative above 1, absolute below;
    ``time``: ``time_from_start`` (s); ``start`` (rad, any joint): how far the first point of a
    recorded trajectory may be from a recorded joint state for that state to count as the one the
    planner planned from (the replay then plans from it); ``stamp`` (s): header stamps a replay of
    a continuous session compares (handovers, jog ticks: :mod:`.timeline`).
    """

    value: float = 1e-9
    time: float = 1e-6
    start: float = 1e-3
    stamp: float = 1e-6


@dataclass(frozen=True)
class Difference:
    """One finding about a message: its topic, its index on the topic (None: about the
    topic's message count) and what disagrees (with the recording, or with an invariant)."""

    topic: str
    index: int | None
    text: str

    def __str__(self) -> str:
        where = self.topic if self.index is None else f"{self.topic}[{self.index}]"
        return f"{where}: {self.text}"


def compare_outputs(recorded: dict[str, Sequence[Any]], replayed: dict[str, Sequence[Any]],
                    tolerances: Tolerances, topics: Sequence[str] = OUTPUTS) -> list[Difference]:
    """Every difference between recorded and replayed messages ``{topic: [msg, ...]}`` on
    ``topics`` (the outputs the bag recorded; a topic it did not record is not compared)."""
    differences: list[Difference] = []
    first_old = _first_goal_id(recorded.get("/boom/plan_status", ()))
    first_new = _first_goal_id(replayed.get("/boom/plan_status", ()))
    for topic in (t for t in OUTPUTS if t in topics):
        old, new = list(recorded.get(topic, ())), list(replayed.get(topic, ()))
        if len(old) != len(new):
            differences.append(Difference(topic, None, f"{len(new)} message(s) replayed, "
                                          f"{len(old)} recorded"))
        for i, (a, b) in enumerate(zip(new, old)):
            if topic == "/boom/plan_status":
                text = _status_difference(a, b, first_new, first_old)
            else:
                text = _trajectory_difference(a, b, tolerances)
            if text:
                differences.append(Difference(topic, i, text))
    return differences


def status_values(status: Any) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def _first_goal_id(statuses: Sequence[Any]) -> int:
    ids = [int(v) for v in (status_values(s).get("goal_id", "") for s in statuses)
           if v.isdigit()]
    return min(ids, default=1)


def _relative(status: Any, first_id: int) -> tuple[str, dict[str, str]]:
    """Status name and values with the goal id counted from 1 and timing and work values
    dropped."""
    values = status_values(status)
    name = status.name
    goal_id = values.get("goal_id", "")
    if goal_id.isdigit():
        relative = str(int(goal_id) - first_id + 1)
        values["goal_id"] = relative
        name = re.sub(rf"\bgoal {goal_id}$", f"goal {relative}", name)
    for key in TIMING_VALUES + WORK_VALUES:
        values.pop(key, None)
    return name, values


def _status_difference(new: Any, old: Any, first_new: int, first_old: int) -> str:
    if new.level != old.level:
        return f"level {_level(new.level)} vs recorded {_level(old.level)} ({new.message!r} vs " \
               f"{old.message!r})"
    if TIMING_TEXT.sub("<t> s old", new.message) != TIMING_TEXT.sub("<t> s old", old.message):
        return f"message {new.message!r} vs recorded {old.message!r}"
    (name_new, values_new), (name_old, values_old) = (_relative(new, first_new),
                                                      _relative(old, first_old))
    if name_new != name_old:
        return f"name {new.name!r} vs recorded {old.name!r}"
    if new.hardware_id != old.hardware_id:
        return f"hardware_id {new.hardware_id!r} vs recorded {old.hardware_id!r}"
    for key in sorted(set(values_new) | set(values_old)):
        a, b = values_new.get(key), values_old.get(key)
        if a != b:
            return f"value {key} {a!r} vs recorded {b!r}"
    return ""


def _level(level: Any) -> str:
    value = level[0] if isinstance(level, (bytes, bytearray)) else int(level)
    return {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}.get(value, str(value))


def _close(a: float, b: float, tolerance: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= tolerance * max(1.0, abs(b))


def _trajectory_difference(new: Any, old: Any, tolerances: Tolerances) -> str:
    if new.header.frame_id != old.header.frame_id:
        return f"frame {new.header.frame_id!r} vs recorded {old.header.frame_id!r}"
    if list(new.joint_names) != list(old.joint_names):
        return f"joint_names {list(new.joint_names)} vs recorded {list(old.joint_names)}"
    if len(new.points) != len(old.points):
        return f"{len(new.points)} points vs recorded {len(old.points)}"
    first = ""
    count = 0
    for k, (p, q) in enumerate(zip(new.points, old.points)):
        t_new = p.time_from_start.sec + p.time_from_start.nanosec * 1e-9
        t_old = q.time_from_start.sec + q.time_from_start.nanosec * 1e-9
        if abs(t_new - t_old) > tolerances.time:
            count += 1
            first = first or f"point {k} time_from_start {t_new:.9f} s vs recorded " \
                             f"{t_old:.9f} s"
        for name in POINT_FIELDS:
            a, b = list(getattr(p, name)), list(getattr(q, name))
            if len(a) != len(b):
                count += 1
                first = first or f"point {k} has {len(a)} {name}, recorded {len(b)}"
                continue
            for j, (x, y) in enumerate(zip(a, b)):
                if not _close(x, y, tolerances.value):
                    count += 1
                    first = first or f"point {k} {name}[{j}] {x:.9g} vs recorded {y:.9g} " \
                                     f"(diff {abs(x - y):.2g})"
    if not count:
        return ""
    return first if count == 1 else f"{first}; {count} values differ"
