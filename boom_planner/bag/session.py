"""A recorded planner session: a bag's planner inputs and outputs, in recorded order.

The planner's inputs are ``/boom/goal``, ``/joint_states``, ``/boom/obstacles``, ``/boom/stop``
and ``/boom/resume``; its outputs ``/boom/joint_trajectory``, ``/boom/cylinder_commands`` and
``/boom/plan_status``.  Other topics in the bag are ignored.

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

INPUTS = ("/boom/goal", "/joint_states", "/boom/obstacles", "/boom/stop", "/boom/resume")
OUTPUTS = ("/boom/joint_trajectory", "/boom/cylinder_commands", "/boom/plan_status")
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
    """The inputs (one list, recorded order) and outputs (per topic) of a bag."""

    path: Path
    inputs: list[Event] = field(default_factory=list)
    outputs: dict[str, list[Event]] = field(default_factory=dict)

    @property
    def goals(self) -> list[Event]:
        return [e for e in self.inputs if e.topic == "/boom/goal"]

    @property
    def has_outputs(self) -> bool:
        return bool(self.outputs.get("/boom/plan_status"))


def load_session(bag_path: str | Path) -> Session:
    """Read the planner topics of a bag; BagError (naming the file) if it has no goals."""
    path = Path(bag_path)
    with open_bag(path) as reader:
        connections = [c for c in reader.connections if c.topic in INPUTS + OUTPUTS]
        classes = check_types(connections, path)
    session = Session(path)
    if not connections:
        raise BagError(path, f"no planner topics in bag (needs {INPUTS[0]}; "
                             f"also replays {', '.join(INPUTS[1:])})")
    for conn, stamp, data in read_raw(path, [c.topic for c in connections]):
        try:
            msg = deserialize_message(data, classes[conn.msgtype])
        except Exception as exc:
            raise BagError(path, f"cannot deserialise a {conn.msgtype} on {conn.topic}: "
                                 f"{' '.join(str(exc).split())}") from None
        event = Event(conn.topic, stamp, data, msg)
        if event.topic in INPUTS:
            session.inputs.append(event)
        else:
            session.outputs.setdefault(event.topic, []).append(event)
    if not session.goals:
        raise BagError(path, "topic /boom/goal missing or empty: no goals to replay")
    return session


def bag_params_file(bag_path: str | Path) -> Path | None:
    """The planner parameter file stored with a bag (``BAG/params.yaml``), if there is one."""
    candidate = Path(bag_path) / PARAMS_NAME
    return candidate if candidate.is_file() else None
