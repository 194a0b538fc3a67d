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

"""A recorded planner session: a bag's planner inputs and outputs, in recorded order.

The planner's inputs are ``/boom/goal``, ``/joint_states``, ``/boom/obstacles``, ``/boom/stop``,
``/boom/resume`` and ``/boom/jog``; its outputs ``/boom/joint_trajectory``,
``/boom/cylinder_commands`` and ``/boom/plan_status``.  A replay compares only the outputs the
bag recorded (a topic is recorded when the bag has it, even with no message: ``ros2 bag record
/boom/goal /joint_states /boom/joint_trajectory`` gives a bag whose trajectories are compared and
whose plan statuses are not); :meth:`Session.not_compared` says which topics were not compared
and why.  The executor's ``/boom/execution`` events are kept apart (``Session.executions``): a
replay of the continuous-control features feeds them to the planner, which takes the executing
trajectory's timing from them.  Other topics in the bag are ignored.

A bag may carry the planner's parameter file as ``params.yaml`` in its directory (the session
generator ``test/data/record_sessions.py`` puts it there): :func:`bag_params_file`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rclpy.serialization import deserialize_message

from .errors import BagError
from .reader import check_types, open_bag, read_raw
from boom_planner.ros.topics import TOPICS

INPUTS = ("/boom/goal", "/joint_states", "/boom/obstacles", "/boom/stop", "/boom/resume",
          "/boom/jog")
OUTPUTS = ("/boom/joint_trajectory", "/boom/cylinder_commands", "/boom/plan_status")
EXECUTION = "/boom/execution"
#: Topics a session may have recorded that a replay does not compare, and why.
UNCOMPARED = {
    "/boom/planner_state": "the planner's state follows the timing of its joint states, which a "
                           "replay holds still",
    "/boom/markers": "drawings of the planner's state (a replay synchronises on them)",
    "/boom/stopped": "published by the planner and the sim alike; a bag does not say by which",
    EXECUTION: "the executor's events: a replay does not run the sim (a continuous session's "
               "are fed to the planner)",
    "/boom/outlet": "published by the sim, which a replay does not run",
    "/boom/cylinder_states": "published by the sim, which a replay does not run",
}
#: Name of the planner parameter file kept in a bag directory.
PARAMS_NAME = "params.yaml"


@dataclass(frozen=True)
class Event:
    """One message: topic, bag timestamp (ns), CDR bytes and the deserialised message."""

    topic: str
    stamp: int
    data: bytes
    msg: Any


@dataclass
class Session:
    """The inputs (one list, recorded order) and outputs (per topic) of a bag, and the names of
    the topics it recorded."""

    path: Path
    inputs: list[Event] = field(default_factory=list)
    outputs: dict[str, list[Event]] = field(default_factory=dict)
    recorded: frozenset[str] = frozenset()
    executions: list[Event] = field(default_factory=list)

    @property
    def goals(self) -> list[Event]:
        return [e for e in self.inputs if e.topic == "/boom/goal"]

    @property
    def compared(self) -> tuple[str, ...]:
        """The planner outputs the bag recorded: the ones a replay compares."""
        return tuple(t for t in OUTPUTS if t in self.recorded)

    @property
    def has_outputs(self) -> bool:
        return bool(self.compared)

    @property
    def has_statuses(self) -> bool:
        return "/boom/plan_status" in self.recorded

    def not_compared(self) -> dict[str, str]:
        """``{topic: why}`` for each planner output not recorded and each recorded topic that a
        replay does not compare."""
        why = {t: "not recorded in the bag" for t in OUTPUTS if t not in self.recorded}
        why.update({t: reason for t, reason in UNCOMPARED.items() if t in self.recorded})
        return why

    @property
    def continuous(self) -> bool:
        """Whether the session uses the continuous-control features: a jog, or a goal the
        recorded planner planned while the boom moved (a re-target)."""
        return any(e.topic == "/boom/jog" for e in self.inputs) or any(
            kv.key == "handover" and kv.value == "moving"
            for e in self.outputs.get("/boom/plan_status", []) for kv in e.msg.values)

    def goal_of(self, stamp: int) -> Event | None:
        """The last goal recorded before bag time ``stamp``."""
        before = [g for g in self.goals if g.stamp <= stamp]
        return before[-1] if before else None


def load_session(bag_path: str | Path) -> Session:
    """Read the planner topics of a bag; BagError (naming the file) if it has no goals (and no
    jog)."""
    path = Path(bag_path)
    with open_bag(path) as bag:
        # The executor's events are read when they have its type (else they are not fed).
        topics = [t for t in bag.topics if t.name in INPUTS + OUTPUTS or (
            t.name == EXECUTION and t.msgtype == TOPICS[EXECUTION].msgtype)]
        classes = check_types(topics, path)
        recorded = frozenset(t.name for t in bag.topics)
    session = Session(path, recorded=recorded)
    if not [t for t in topics if t.name != EXECUTION]:
        raise BagError(path, f"no planner topics in bag (needs {INPUTS[0]}; "
                             f"also replays {', '.join(INPUTS[1:])})")
    for topic, stamp, data in read_raw(path, sorted({t.name for t in topics})):
        try:
            msg = deserialize_message(data, classes[topic.msgtype])
        except Exception as exc:
            raise BagError(path, f"cannot deserialise a {topic.msgtype} on {topic.name}: "
                                 f"{' '.join(str(exc).split())}") from None
        event = Event(topic.name, stamp, data, msg)
        if event.topic in INPUTS:
            session.inputs.append(event)
        elif event.topic == EXECUTION:
            session.executions.append(event)
        else:
            session.outputs.setdefault(event.topic, []).append(event)
    if not session.goals and not any(e.topic == "/boom/jog" for e in session.inputs):
        raise BagError(path, "topic /boom/goal missing or empty: no goals to replay")
    return session


def bag_params_file(bag_path: str | Path) -> Path | None:
    """The planner parameter file stored with a bag (``BAG/params.yaml``), if there is one."""
    candidate = Path(bag_path) / PARAMS_NAME
    return candidate if candidate.is_file() else None
