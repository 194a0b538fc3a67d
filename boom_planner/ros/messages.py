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

"""Message conversions shared by the nodes and the bag tools: stamps, joint states, trajectories,
obstacle markers.  Plain functions from messages to numpy / core types and back; no node state.

Obstacle markers (``boom/obstacles``): CUBE (size = scale), SPHERE (radius = scale.x / 2) and
CYLINDER (radius = scale.x / 2, length = scale.z, axis = local z) in the planner's frame (or an
empty frame) become obstacles named ``marker/<ns>/<id>``.  ADD adds or replaces, DELETE removes
``(ns, id)``, DELETEALL removes every marker obstacle.  The clearance is read from the marker's
``text`` field as ``clearance=1.5`` (metres, surface to surface); without it the obstacle gets
the default clearance in force when the scene is built.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np
from builtin_interfaces.msg import Duration, Time
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

from boom_planner.config import PlannerConfig
from boom_planner.scene import Obstacle
from boom_planner.trajectory import Trajectory

#: Marker text key of an obstacle's clearance.
CLEARANCE_KEY = "clearance="


def to_duration(seconds: float) -> Duration:
    sec = math.floor(seconds)
    nanosec = int(round((seconds - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return Duration(sec=int(sec), nanosec=nanosec)


def from_duration(d: Duration) -> float:
    return d.sec + d.nanosec * 1e-9


def stamp_seconds(t: Time) -> float:
    return t.sec + t.nanosec * 1e-9


def to_time(seconds: float) -> Time:
    """A ROS time (``builtin_interfaces/Time``) of ``seconds`` since the epoch."""
    sec = math.floor(seconds)
    return Time(sec=int(sec), nanosec=min(999_999_999, int(round((seconds - sec) * 1e9))))


def seconds_of_text(text: str) -> float | None:
    """The seconds of a ``sec.nanosec`` stamp text (:func:`stamp_text`), None if it is not one."""
    sec, _, nanosec = text.partition(".")
    try:
        return int(sec) + int(nanosec or 0) * 1e-9
    except ValueError:
        return None


def stamp_text(t: Time) -> str:
    """A header stamp as ``sec.nanosec`` (the goal key the remote controller matches on)."""
    return f"{t.sec}.{t.nanosec:09d}"


def quaternion_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    """Rotation matrix of a (normalised here) quaternion; ValueError for a zero quaternion."""
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(norm) or norm < 1e-9:
        raise ValueError("orientation is not a valid quaternion")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def joint_vector(names: Sequence[str], positions: Sequence[float],
                 wanted: Sequence[str]) -> np.ndarray:
    """Positions of ``wanted`` joints from a by-name message; ValueError saying what is wrong."""
    if len(names) != len(positions):
        raise ValueError(f"joint state has {len(names)} names but {len(positions)} positions")
    doubled = sorted({n for n in wanted if list(names).count(n) > 1})
    if doubled:
        raise ValueError(f"joint state names {', '.join(doubled)} more than once")
    index: Mapping[str, int] = {n: i for i, n in enumerate(names)}
    missing = [n for n in wanted if n not in index]
    if missing:
        raise ValueError(f"joint state lacks {', '.join(missing)}")
    q = np.array([positions[index[n]] for n in wanted], dtype=float)
    if not np.all(np.isfinite(q)):
        raise ValueError("joint state has a non-finite position")
    return q


def cylinder_names(n: int) -> list[str]:
    """The cylinders' names in ``boom/cylinder_commands`` and ``boom/cylinder_states``."""
    return [f"cylinder_{i + 1}" for i in range(n)]


def marker_obstacle(marker: Marker, default_clearance: float) -> Obstacle:
    """A visualization marker as a scene obstacle; ValueError saying what is wrong."""
    name = f"marker/{marker.ns}/{marker.id}"
    clearance = default_clearance
    for token in marker.text.replace(",", " ").replace(";", " ").split():
        if token.startswith(CLEARANCE_KEY):
            try:
                clearance = float(token[len(CLEARANCE_KEY):])
            except ValueError:
                raise ValueError(f"{name}: cannot read {token!r} (write clearance=1.5)") from None
    if not math.isfinite(clearance) or clearance < 0:
        raise ValueError(f"{name}: clearance must be finite and not negative")
    p, o, s = marker.pose.position, marker.pose.orientation, marker.scale
    position = np.array([p.x, p.y, p.z], dtype=float)
    scale = np.array([s.x, s.y, s.z], dtype=float)
    if not (np.all(np.isfinite(position)) and np.all(np.isfinite(scale))):
        raise ValueError(f"{name}: non-finite pose or scale")
    rotation = quaternion_matrix(o.x, o.y, o.z, o.w)
    if marker.type == Marker.CUBE:
        if np.any(scale <= 0):
            raise ValueError(f"{name}: a CUBE needs a positive scale")
        return Obstacle(name, "box", clearance, position=position, rotation=rotation, size=scale)
    if marker.type == Marker.SPHERE:
        if scale[0] <= 0:
            raise ValueError(f"{name}: a SPHERE needs a positive scale.x")
        return Obstacle(name, "sphere", clearance, position=position, radius=scale[0] / 2.0)
    if marker.type == Marker.CYLINDER:
        if scale[0] <= 0 or scale[2] <= 0:
            raise ValueError(f"{name}: a CYLINDER needs positive scale.x and scale.z")
        return Obstacle(name, "cylinder", clearance, position=position, rotation=rotation,
                        radius=scale[0] / 2.0, length=scale[2])
    raise ValueError(f"{name}: marker type {marker.type} is not CUBE, SPHERE or CYLINDER")


def update_markers(markers: Mapping[tuple[str, int], Marker], msg: MarkerArray,
                   frame_id: str, default_clearance: float
                   ) -> tuple[dict[tuple[str, int], Marker], bool, list[str]]:
    """The obstacle markers after ``msg`` (see the module docstring): a new ``{(ns, id):
    Marker}`` of the markers that make valid obstacles, whether it changed, and a warning per
    marker ignored (wrong frame, bad shape).  Markers are kept, not obstacles, so that an
    obstacle without a clearance of its own gets the default in force when the scene is built
    (:func:`marker_obstacles`)."""
    markers = dict(markers)
    changed = False
    warnings: list[str] = []
    for marker in msg.markers:
        key = (marker.ns, marker.id)
        if marker.action == Marker.DELETEALL:
            changed |= bool(markers)
            markers.clear()
        elif marker.action == Marker.DELETE:
            changed |= markers.pop(key, None) is not None
        elif marker.action == Marker.ADD:
            if marker.header.frame_id not in ("", frame_id):
                warnings.append(f"obstacle marker/{marker.ns}/{marker.id} ignored: frame "
                                f"'{marker.header.frame_id}' is not '{frame_id}'")
                continue
            try:
                marker_obstacle(marker, default_clearance)
            except ValueError as exc:
                warnings.append(f"obstacle ignored: {exc}")
                continue
            markers[key] = marker
            changed = True
    return markers, changed, warnings


def marker_obstacles(markers: Mapping[tuple[str, int], Marker],
                     default_clearance: float) -> list[Obstacle]:
    """The obstacles of kept markers, with ``default_clearance`` where a marker sets none."""
    return [marker_obstacle(m, default_clearance) for m in markers.values()]


def trajectory_message(config: PlannerConfig, traj: Trajectory, stamp: Any,
                       frame_id: str) -> JointTrajectory:
    msg = JointTrajectory()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.joint_names = list(config.boom.joint_names)
    for t, q, qd, qdd in zip(traj.t, traj.q, traj.qd, traj.qdd):
        msg.points.append(JointTrajectoryPoint(
            positions=q.tolist(), velocities=qd.tolist(), accelerations=qdd.tolist(),
            time_from_start=to_duration(float(t))))
    return msg


def cylinder_message(config: PlannerConfig, traj: Trajectory, stamp: Any,
                     frame_id: str) -> JointTrajectory | None:
    """Cylinder commands from the hydraulics model (None while the config has none)."""
    hydraulics = getattr(config, "hydraulics", None)
    if hydraulics is None:
        return None
    cyl = hydraulics.cylinder_trajectory(traj.t, traj.q, traj.qd)
    msg = JointTrajectory()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.joint_names = cylinder_names(cyl.stroke.shape[1])
    for k, t in enumerate(traj.t):
        msg.points.append(JointTrajectoryPoint(
            positions=cyl.stroke[k].tolist(), velocities=cyl.rod_speed[k].tolist(),
            effort=cyl.valve_current[k].tolist(), time_from_start=to_duration(float(t))))
    return msg
