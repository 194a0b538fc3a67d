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

"""Replaying a recorded session into a live planner_node, as a regression test.

::

    from boom_planner.bag.replay import replay_bag
    result = replay_bag("test/data/section6", check=True)
    for line in result.findings:
        print(line)

By default the replay starts its own ``planner_node`` (the installed console script) in a private
namespace (``/boom_replay_<pid>``, so a sim or remote on the same ROS domain cannot interfere)
with the bag's parameter file (``BAG/params.yaml``), a given one, or the shipped default, and
``-p seed:=N`` if a seed is given; ``start_planner=False`` talks to a planner that is already
running (in ``namespace``, default the root).  The planner's own parameters (read back through
its parameter services) give the boom, the scene file and ``frame_id`` used for the checks.

Feeding is made deterministic instead of timed:

* inputs go out in recorded order; after each goal the replay waits for that goal's
  ``plan_status`` before it feeds anything else;
* the joint state a goal is planned from is held (republished at 20 Hz, so it never goes stale
  and never drifts while the swarm runs).  It is the recorded joint state nearest to the first
  point of the recorded trajectory for that goal (the state the recorded planner actually planned
  from, up to ``Tolerances.start``), or without one the last joint state recorded before the
  goal; none is held when the recording had none fresher than ``max_state_age`` at the goal
  (a stale-state refusal is replayed as one);
* before each goal, and after each obstacle, stop, resume or jog message, the replay waits
  until the planner's ``boom/markers`` (published on change and every 0.5 s, stamped) show that
  it has the held joint state (the boom line strip, or none) and the obstacles fed so far: the
  planner has then taken every input before the goal.  A planner that publishes the latched
  ``boom/planner_state`` must also say there that it is ready (or, when the replay holds no
  joint state, that it waits for one); a planner without that topic is judged by the markers
  alone.

Only the outputs the bag recorded are compared (see :mod:`.session`); the result names the
topics not compared and why.  Without recorded plan statuses, the trajectory recorded after a
goal (before the next one) is taken as that goal's plan.

The replay's node is spun by one thread that the replay stops and joins before the node is
destroyed, so that no callback runs on a destroyed handle at exit.

What cannot be replayed this way shows up as a difference: a goal superseded by the next one, or
a stop that arrived while a plan was running (inputs recorded during a plan are fed after its
status).

A session that uses the continuous-control features (a jog, or a goal the recording planned
while the boom moved: :attr:`.session.Session.continuous`) is replayed differently, on the bag's
timeline: the planner runs with ``use_sim_time:=true`` on the replay's ``/clock`` (in its
namespace), every recorded input and executor event goes out at its recorded time on that clock,
and the clock stands still while the planner plans (:mod:`.timeline`).  Its handover and
jog-tick stamps are compared too (``Tolerances.stamp``).  Such a bag needs ``/boom/execution``
(the executor's timing; without it the replay says so as a finding), and a ``--running``
planner must be on simulated time (else exit 2).

The planner is started with the bag's parameter file; a section for ``planner_node`` (which ROS
matches against ``/planner_node`` only) is renamed to the replay's namespace in a copy, so that
it applies (a seed or ``handover_lead_s`` set there).
"""

from __future__ import annotations

import array
import os
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import rclpy
import yaml
from builtin_interfaces.msg import Time as RosTime
from diagnostic_msgs.msg import DiagnosticStatus
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from visualization_msgs.msg import Marker, MarkerArray

from boom_planner.config import ConfigError, PlannerConfig, config_from_params, read_parameter_file
from boom_planner.jog import JogController
from boom_planner.jog_command import jog_command
from boom_planner.jog_settings import JogSettings, jog_settings_from_params
from boom_planner.kinematics import joint_points
from boom_planner.nodes.planner_node import JOG_STEPS
from boom_planner.planner import Planner
from boom_planner.ros.messages import (joint_vector, marker_obstacles, stamp_seconds,
                                       stamp_text, update_markers)
from boom_planner.ros.parameters import core_names, default_params_file
from boom_planner.ros.processes import node_command, stop_process
from boom_planner.scene import Scene, load_scene
from boom_planner.workspace import reachable_scene, with_ground

from .compare import Difference, Tolerances, compare_outputs, status_values
from .errors import BagError, ReplayError
from .invariants import GOAL_TOLERANCE, check_invariants
from .reader import message_class
from .session import (EXECUTION, INPUTS, OUTPUTS, Event, Session, bag_params_file,
                      load_session)
from .timeline import TimelineReplayer, ambiguous_ticks, missing_execution, stamp_differences
from boom_planner.ros.topics import TOPICS

#: Seconds before an unanswered parameter request to the planner is sent again.
PARAMETER_RETRY = 5.0
#: Parameters of planner_node itself (beside the core schema) that the replay needs.
NODE_PARAMETERS = ("frame_id", "obstacles_file", "max_state_age", "seed", "handover_lead_s",
                   "jog_rate_hz", "use_sim_time")
#: planner_node's defaults for them, for checking recorded outputs without a planner.
NODE_DEFAULTS = {"frame_id": "boom_base", "obstacles_file": "", "max_state_age": 0.5,
                 "handover_lead_s": 0.3, "jog_rate_hz": 20.0, "use_sim_time": False}
#: Wall-clock period (s) at which the replay's clock is published again while it stands still
#: (the planner subscribes to it best effort).
CLOCK_REPUBLISH = 0.05
#: Rate (Hz) at which the held joint state is republished.
HOLD_RATE = 20.0
#: Longest wait (s) of one spin of the replay's executor: how soon it notices a stop.
SPIN_PERIOD = 0.05
#: Marker namespaces of the planner's boom line strip and its obstacles.
BOOM_NS, OBSTACLES_NS = "boom", "obstacles"

#: The replay's clock: as rclpy's time source subscribes to it.
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)

#: The planner executable and node name a replay starts and talks to.
PLANNER_NODE = "planner_node"


@dataclass
class ReplayResult:
    """What a replay found; ``findings`` are the lines to print (empty: all agree)."""

    bag: Path
    goals: int
    seconds: float
    outputs: dict[str, list[Any]]
    compared: bool
    checked: bool
    differences: list[Difference] = field(default_factory=list)
    violations: list[Difference] = field(default_factory=list)
    not_compared: dict[str, str] = field(default_factory=dict)

    @property
    def findings(self) -> list[str]:
        return [str(d) for d in self.differences] + \
            [f"invariant: {v}" for v in self.violations]

    @property
    def notes(self) -> list[str]:
        """One line per topic not compared, with the reason."""
        return [f"not compared: {topic}: {why}" for topic, why in self.not_compared.items()]

    @property
    def ok(self) -> bool:
        return not self.differences and not self.violations


@dataclass(frozen=True)
class PlannerSetup:
    """The planner's configuration as the checks need it."""

    config: PlannerConfig
    frame_id: str
    file_scene: Scene
    max_state_age: float
    handover_lead: float = 0.3
    jog_period: int = 50_000_000        # ns
    sim_time: bool = False
    jog: JogSettings = field(default_factory=JogSettings)


# ---------------------------------------------------------------------------------- setup
def _plain(value: Any) -> Any:
    return list(value) if isinstance(value, (array.array, tuple)) else value


def planner_setup(params: dict[str, Any], where: str | Path) -> PlannerSetup:
    """Config, frame and scene from planner_node parameters; BagError naming ``where``."""
    try:
        config = config_from_params(params)
        scene_file = params.get("obstacles_file") or ""
        scene = load_scene(scene_file, config.collision.default_clearance,
                           config.collision.power_line_rule) if scene_file else Scene()
        jog = jog_settings_from_params({k: v for k, v in params.items() if k.startswith("jog.")})
    except ConfigError as exc:
        raise BagError(where, f"planner parameters: {exc}") from None
    return PlannerSetup(config, str(params["frame_id"]), scene, float(params["max_state_age"]),
                        float(params.get("handover_lead_s", NODE_DEFAULTS["handover_lead_s"])),
                        int(1e9 / float(params.get("jog_rate_hz", NODE_DEFAULTS["jog_rate_hz"]))),
                        bool(params.get("use_sim_time", False)), jog)


def jog_predictor(setup: PlannerSetup, session: Session) -> Any:
    """The planner's jog controller for the session's scene, as :mod:`.timeline` asks it: what
    one tick streams from ``q``, ``qd`` with a jog message (None for a command it refuses)."""
    config = setup.config
    clearance = config.collision.default_clearance
    markers: dict = {}
    for event in session.inputs:
        if event.topic == "/boom/obstacles":
            markers, _, _ = update_markers(markers, event.msg, setup.frame_id, clearance)
    scene = with_ground(setup.file_scene.merged(marker_obstacles(markers, clearance)),
                        config.boom, clearance)
    planner = Planner(config, reachable_scene(scene, config.boom, config.collision))
    controller = JogController(config, planner.collision, setup.jog)

    def predict(q: np.ndarray, qd: np.ndarray, msg: Any, dt: float, now: float) -> Any:
        t, r = msg.twist.linear, msg.twist.angular
        try:
            command = jog_command(msg.header.frame_id, (t.x, t.y, t.z), (r.x, r.y, r.z),
                                  stamp_seconds(msg.header.stamp) or now,
                                  base_frame=setup.frame_id)
            return controller.horizon(q, qd, command, dt, JOG_STEPS, now=now).trajectory.q
        except ValueError:
            return None

    return predict


def file_parameters(params_file: str | Path | None) -> tuple[dict[str, Any], Path]:
    """The parameters planner_node would run with from ``params_file`` (shipped defaults under
    it), without starting it; and the file's path."""
    path = Path(params_file) if params_file else default_params_file()
    try:
        params = {**read_parameter_file(default_params_file()), **read_parameter_file(path)}
    except ConfigError as exc:
        raise BagError(path, str(exc)) from None
    return {**NODE_DEFAULTS, **params}, path


# ------------------------------------------------------------------------------- the node
class _ReplayNode(Node):
    """Publishes the inputs, holds a joint state, collects outputs and markers."""

    def __init__(self, namespace: str, context: Context) -> None:
        super().__init__("boom_bag_replay", context=context)
        self.namespace = namespace.rstrip("/")
        self.cond = threading.Condition()
        self.outputs: dict[str, list[Any]] = {t: [] for t in OUTPUTS}
        self.markers: list[tuple[int, MarkerArray]] = []     # (received ns, msg)
        self.planner_state: DiagnosticStatus | None = None
        self.held: JointState | None = None
        self.publishers_ = {
            name: self.create_publisher(message_class(TOPICS[name].msgtype), self.name_of(name),
                                        TOPICS[name].qos) for name in INPUTS + (EXECUTION,)}
        self.clock_pub = self.create_publisher(Clock, self.name_of("/clock"), CLOCK_QOS)
        self._clock_ns: int | None = None
        self._clock_lock = threading.Lock()
        self.create_timer(CLOCK_REPUBLISH, self._republish_clock)
        self.subscriptions_ = [
            self.create_subscription(message_class(TOPICS[name].msgtype), self.name_of(name),
                                     lambda msg, name=name: self._keep(name, msg),
                                     TOPICS[name].qos) for name in OUTPUTS]
        self.subscriptions_.append(self.create_subscription(
            MarkerArray, self.name_of("/boom/markers"), self._on_markers,
            TOPICS["/boom/markers"].subscribe))
        self._state_subscription = self.create_subscription(
            DiagnosticStatus, self.name_of("/boom/planner_state"), self._on_planner_state,
            TOPICS["/boom/planner_state"].subscribe)
        self.create_timer(1.0 / HOLD_RATE, self._hold)

    def name_of(self, topic: str) -> str:
        return self.namespace + topic

    def set_clock(self, ns: int) -> None:
        """Publish the replay's clock (ns), and again while it stands still."""
        with self._clock_lock:
            self._clock_ns = ns
            self.clock_pub.publish(Clock(clock=RosTime(sec=ns // 10**9, nanosec=ns % 10**9)))

    def _republish_clock(self) -> None:
        with self._clock_lock:
            if self._clock_ns is not None:
                ns = self._clock_ns
                self.clock_pub.publish(Clock(clock=RosTime(sec=ns // 10**9,
                                                           nanosec=ns % 10**9)))

    def acked(self, topic: str, timeout: float) -> None:
        """Wait until every reader of ``topic`` acknowledged what was published on it."""
        self.publishers_[topic].wait_for_all_acked(Duration(seconds=timeout))

    def _keep(self, topic: str, msg: Any) -> None:
        with self.cond:
            self.outputs[topic].append(msg)
            self.cond.notify_all()

    def _on_markers(self, msg: MarkerArray) -> None:
        with self.cond:
            self.markers.append((time.time_ns(), msg))
            del self.markers[:-20]
            self.cond.notify_all()

    def _on_planner_state(self, msg: DiagnosticStatus) -> None:
        with self.cond:
            self.planner_state = msg
            self.cond.notify_all()

    def reports_state(self) -> bool:
        """Whether the planner publishes ``boom/planner_state`` (else: markers alone)."""
        return self._state_subscription.get_publisher_count() > 0

    def _hold(self) -> None:
        held = self.held
        if held is not None:
            held.header.stamp = self.get_clock().now().to_msg()
            self.publishers_["/joint_states"].publish(held)

    def hold(self, data: bytes | None) -> None:
        """Republish ``data`` (a serialised JointState) from now on, stamped now (the planner
        checks the stamps of joint states); None: publish none."""
        self.held = None if data is None else deserialize_message(data, JointState)
        self._hold()

    def wait(self, condition: Callable[[], bool], timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        with self.cond:
            while not condition():
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self.cond.wait(min(remaining, 0.1))
        return True

    def connected(self, inputs: Sequence[str]) -> bool:
        """The planner subscribes to ``inputs`` and publishes every output and its markers."""
        return all(self.publishers_[t].get_subscription_count() > 0 for t in inputs) and \
            all(s.get_publisher_count() > 0 for s in self.subscriptions_)

    def unheard(self, inputs: Sequence[str]) -> list[str]:
        return [t for t in inputs if self.publishers_[t].get_subscription_count() == 0]


# ---------------------------------------------------------------------------- the replay
class _Replayer:
    """One replay of a session into a connected planner (see the module docstring)."""

    def __init__(self, node: _ReplayNode, session: Session, setup: PlannerSetup,
                 tolerances: Tolerances, plan_timeout: float, sync_timeout: float) -> None:
        self.node = node
        self.session = session
        self.setup = setup
        self.tolerances = tolerances
        self.plan_timeout = plan_timeout
        self.sync_timeout = sync_timeout
        self.markers: dict = {}
        self.expected_q: np.ndarray | None = None
        recorded = session.outputs.get("/boom/plan_status", [])
        self._recorded_status = [(e.stamp, e.msg) for e in recorded]
        self._trajectory_events = session.outputs.get("/boom/joint_trajectory", [])
        self._recorded_trajectories = [e.msg for e in self._trajectory_events]
        self._ok_seen = 0

    def run(self) -> None:
        previous_goal = -1
        for event in self.session.inputs:
            if event.topic == "/joint_states":
                continue        # the state each goal is planned from is chosen at the goal
            if event.topic == "/boom/goal":
                self._goal(event, previous_goal)
                previous_goal = event.stamp
                continue
            publisher = self.node.publishers_[event.topic]
            publisher.publish(event.data)
            if event.topic == "/boom/obstacles":     # its effect shows in the markers
                self.markers, _, _ = update_markers(
                    self.markers, event.msg, self.setup.frame_id,
                    self.setup.config.collision.default_clearance)
            else:       # a stop's or resume's does not: the planner's reader has it once acked
                publisher.wait_for_all_acked(Duration(seconds=self.sync_timeout))
            self._sync(f"the {event.topic} message at {event.stamp}")

    # ---- one goal --------------------------------------------------------------------------
    def _goal(self, goal: Event, previous_goal: int) -> None:
        stamp = stamp_text(goal.msg.header.stamp)
        status_time, trajectory = self._recorded_plan(stamp) if self.session.has_statuses \
            else self._plan_after(goal)
        state = self._start_state(goal, previous_goal, status_time, trajectory)
        self.node.hold(None if state is None else state.data)
        self.expected_q = None if state is None else self._usable(state)
        self._sync(f"goal {stamp}")
        self.node.publishers_["/boom/goal"].publish(goal.data)
        statuses = self.node.outputs["/boom/plan_status"]
        if not self.node.wait(lambda: any(status_values(s).get("goal_stamp") == stamp
                                          for s in statuses), self.plan_timeout):
            raise ReplayError(f"no plan status for goal {stamp} within {self.plan_timeout:g} s")

    def _recorded_plan(self, stamp: str) -> tuple[int | None, Any]:
        """Bag time of the recorded status of the goal and its trajectory (if it planned)."""
        for k, (t, status) in enumerate(self._recorded_status):
            if status_values(status).get("goal_stamp") == stamp:
                del self._recorded_status[k]
                if status.level != DiagnosticStatus.OK:
                    return t, None
                index, self._ok_seen = self._ok_seen, self._ok_seen + 1
                trajectories = self._recorded_trajectories
                return t, trajectories[index] if index < len(trajectories) else None
        return None, None

    def _plan_after(self, goal: Event) -> tuple[int | None, Any]:
        """Without recorded statuses: the first trajectory recorded after ``goal`` (and before
        the next goal), with its bag time."""
        for event in self._trajectory_events:
            if event.stamp >= goal.stamp:
                if self.session.goal_of(event.stamp) is goal:
                    return event.stamp, event.msg
                break
        return None, None

    def _usable(self, state: Event) -> np.ndarray | None:
        try:
            return joint_vector(state.msg.name, state.msg.position,
                                self.setup.config.boom.joint_names)
        except ValueError:
            return None

    def _start_state(self, goal: Event, previous_goal: int, status_time: int | None,
                     trajectory: Any) -> Event | None:
        """The joint state to hold for a goal (see the module docstring), None for stale."""
        states = [e for e in self.session.inputs if e.topic == "/joint_states"]
        before = [e for e in states if e.stamp <= goal.stamp]
        if trajectory is not None and trajectory.points:
            start = np.asarray(trajectory.points[0].positions, dtype=float)
            window = [e for e in states if previous_goal < e.stamp <= status_time]
            best, distance = None, np.inf
            for event in window:
                q = self._usable(event)
                if q is not None and q.shape == start.shape:
                    d = float(np.max(np.abs(q - start)))
                    if d < distance:
                        best, distance = event, d
            if best is not None and distance <= self.tolerances.start:
                return best
        if not before or (goal.stamp - before[-1].stamp) / 1e9 > self.setup.max_state_age:
            return None
        return before[-1]

    # ---- synchronisation -------------------------------------------------------------------
    def _sync(self, what: str) -> None:
        """Wait until a markers message newer than now shows the held state and obstacles."""
        since = time.time_ns()
        boom = self.setup.config.boom
        clearance = self.setup.config.collision.default_clearance
        scene = with_ground(self.setup.file_scene.merged(marker_obstacles(self.markers,
                                                                          clearance)),
                            boom, clearance)
        want_boom = None if self.expected_q is None else joint_points(boom, self.expected_q)
        want_obstacles = sorted(tuple(np.round(o.position, 6)) for o in scene.obstacles
                                if o.kind in ("box", "sphere", "cylinder"))

        def shows(received: int, msg: MarkerArray) -> bool:
            stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in msg.markers]
            if received < since or max(stamps, default=0) and max(stamps) < since:
                return False
            strips = [m for m in msg.markers if m.ns == BOOM_NS and m.action == Marker.ADD]
            if (want_boom is None) != (not strips):
                return False
            if want_boom is not None:
                points = np.array([[p.x, p.y, p.z] for p in strips[0].points])
                if points.shape != want_boom.shape or not np.allclose(points, want_boom,
                                                                      atol=1e-6):
                    return False
            drawn = [m for m in msg.markers if m.ns == OBSTACLES_NS and m.action == Marker.ADD]
            solids = sorted((round(m.pose.position.x, 6), round(m.pose.position.y, 6),
                             round(m.pose.position.z, 6)) for m in drawn
                            if m.type in (Marker.CUBE, Marker.SPHERE, Marker.CYLINDER))
            return len(drawn) == len(scene) and solids == want_obstacles

        reports_state = self.node.reports_state()

        def state_agrees() -> bool:
            if not reports_state:
                return True
            state = self.node.planner_state
            if state is None:
                return False
            value = status_values(state).get("state", "")
            if want_boom is None:       # a stopped planner says so before it says it waits
                return value in ("waiting", "stopped")
            return value not in ("waiting", "starting")

        if not self.node.wait(lambda: state_agrees() and any(shows(t, m)
                                                             for t, m in self.node.markers),
                              self.sync_timeout):
            if not state_agrees():
                state = self.node.planner_state
                raise ReplayError(
                    f"the planner's boom/planner_state did not say "
                    f"{'it waits for joint states' if want_boom is None else 'it is ready'} "
                    f"within {self.sync_timeout:g} s (before {what}; it says "
                    f"{state.message if state is not None else 'nothing'!r})")
            raise ReplayError(f"the planner's boom/markers did not show the replayed joint state "
                              f"and obstacles within {self.sync_timeout:g} s (before {what}); "
                              f"is something else publishing to it?")


# ---------------------------------------------------------------------------------- API
def replay_bag(bag: str | Path, *, params_file: str | Path | None = None,
               seed: int | None = None, start_planner: bool = True,
               namespace: str | None = None, check: bool = False,
               tolerances: Tolerances = Tolerances(), goal_tolerance: float = GOAL_TOLERANCE,
               plan_timeout: float = 120.0, startup_timeout: float = 60.0,
               sync_timeout: float = 15.0) -> ReplayResult:
    """Replay ``bag`` into a planner, compare with its recorded outputs (if it has any) and,
    with ``check``, check the invariants of the replayed outputs.

    Raises BagError (bad bag, parameters, or a planner that will not start: exit 2) or
    ReplayError (the planner stopped answering: exit 1).
    """
    began = time.monotonic()
    session = load_session(bag)
    if not session.has_outputs and not check:
        raise BagError(bag, f"no recorded outputs ({', '.join(OUTPUTS)}) to compare with; "
                            f"use --check-invariants")
    if not start_planner and seed is not None:
        raise ValueError("a seed needs a planner started by the replay")
    params_file = params_file or bag_params_file(bag)
    _, params_path = file_parameters(params_file)    # a bad file fails here, in one line
    ns = namespace if namespace is not None else (f"/boom_replay_{os.getpid()}"
                                                  if start_planner else "")
    continuous = session.continuous
    fed = sorted({"/boom/goal", "/joint_states"} | {e.topic for e in session.inputs}
                 | ({EXECUTION} if continuous and session.executions else set()))
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    log = tempfile.TemporaryFile("w+")
    log_dir = tempfile.TemporaryDirectory(prefix="boom_bag_replay_")
    process = None
    try:
        if start_planner:
            extra = ["-r", f"__ns:={ns}"] if ns else []
            if continuous:      # on the replay's clock (see .timeline)
                extra += ["-p", "use_sim_time:=true", "-r", f"/clock:={ns}/clock"]
            if seed is not None:
                extra += ["-p", f"seed:={int(seed)}"]
            process = _start_planner(_in_namespace(params_path, ns, log_dir.name), extra, log)
        node = _ReplayNode(ns, context)
        spinner = _Spinner(node, context)
        try:
            setup = _live_setup(node, ns, params_path, process, log, startup_timeout)
            if not node.wait(lambda: node.connected(fed), startup_timeout):
                unheard = node.unheard(fed)
                raise ReplayError(f"planner_node in namespace '{ns or '/'}' did not connect "
                                  f"to the replay within {startup_timeout:g} s"
                                  + (f" (no subscriber on {', '.join(unheard)})"
                                     if unheard else ""))
            if continuous:
                if not setup.sim_time:
                    raise BagError(bag, f"this session re-targets or jogs: its replay needs "
                                        f"planner_node in namespace '{ns or '/'}' on simulated "
                                        f"time (-p use_sim_time:=true), on the replay's /clock")
                if not node.wait(lambda: node.clock_pub.get_subscription_count() > 0,
                                 startup_timeout):
                    raise ReplayError(f"planner_node in namespace '{ns or '/'}' did not "
                                      f"subscribe to the replay's clock within "
                                      f"{startup_timeout:g} s")
                TimelineReplayer(node, session, setup.handover_lead, setup.jog_period,
                                 plan_timeout, sync_timeout,
                                 jog_predictor(setup, session)).run()
            else:
                _Replayer(node, session, setup, tolerances, plan_timeout, sync_timeout).run()
            _wait_for_trajectories(node, sync_timeout)
            outputs = {t: list(node.outputs[t]) for t in OUTPUTS}
        finally:
            spinner.stop()
            node.destroy_node()
    finally:
        if process is not None:
            stop_process(process)
        log.close()
        log_dir.cleanup()
        rclpy.try_shutdown(context=context)
    recorded = {t: [e.msg for e in session.outputs.get(t, [])] for t in OUTPUTS}
    differences = compare_outputs(recorded, outputs, tolerances, session.compared) \
        if session.has_outputs else []
    not_compared = session.not_compared()
    if continuous:
        differences = missing_execution(session) + differences
        if "/boom/joint_trajectory" in session.compared:
            differences += stamp_differences(session, outputs["/boom/joint_trajectory"],
                                             tolerances.stamp)
            differences += _explained(differences, ambiguous_ticks(session, setup.jog_period))
            not_compared["header stamps of plans from rest"] = (
                "stamped when published: on the replay's held clock at their goal's time, in "
                "the recording its planning latency later")
    violations = check_invariants(session.inputs, outputs, setup.config, setup.file_scene,
                                  setup.frame_id, goal_tolerance) if check else []
    return ReplayResult(Path(bag), len(session.goals), time.monotonic() - began, outputs,
                        session.has_outputs, check, differences, violations, not_compared)


class _Spinner:
    """Spins a node in one thread until :meth:`stop`, which returns once the thread has left
    the executor, so that the node can then be destroyed with no callback running.

    (``executor.shutdown(timeout)`` on an executor spinning in another thread may return before
    that thread leaves its wait set; destroying the node then raised ``InvalidHandle`` in the
    thread, 6 of 90 runs.)
    """

    def __init__(self, node: Node, context: Context) -> None:
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(node)
        self._stopping = threading.Event()
        self.thread = threading.Thread(target=self._spin, name="boom_bag_replay_spin",
                                       daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while not self._stopping.is_set():
            self.executor.spin_once(timeout_sec=SPIN_PERIOD)

    def stop(self) -> None:
        self._stopping.set()
        self.thread.join()
        self.executor.shutdown(timeout_sec=0)


def check_recorded(bag: str | Path, *, params_file: str | Path | None = None,
                   goal_tolerance: float = GOAL_TOLERANCE) -> list[Difference]:
    """The invariants checked on a bag's recorded outputs, with no planner running."""
    session = load_session(bag)
    if "/boom/joint_trajectory" not in session.recorded:
        raise BagError(bag, "no recorded outputs (/boom/joint_trajectory) to check")
    params, path = file_parameters(params_file or bag_params_file(bag))
    setup = planner_setup(params, path)
    outputs = {t: [e.msg for e in session.outputs.get(t, [])] for t in OUTPUTS}
    stamps = None if session.has_statuses else \
        [e.stamp for e in session.outputs.get("/boom/joint_trajectory", [])]
    return check_invariants(session.inputs, outputs, setup.config, setup.file_scene,
                            setup.frame_id, goal_tolerance, stamps)


# ------------------------------------------------------------------------------ helpers
def _explained(differences: list[Difference], ambiguities: list[tuple[int, str]]
               ) -> list[Difference]:
    """The ambiguities of the recording (``(trajectory index, why)``) that come before a
    difference of the commands: what explains it."""
    commands = [d for d in differences if d.topic in ("/boom/joint_trajectory",
                                                      "/boom/cylinder_commands")]
    return [Difference("/boom/joint_trajectory", i, why) for i, why in ambiguities
            if any(d.index is None or d.index >= i for d in commands)]


def _in_namespace(params_path: Path, ns: str, directory: str) -> Path:
    """The parameter file for a planner in namespace ``ns``: a section for ``planner_node``
    names the node without its namespace, which ROS matches against ``/planner_node`` only (the
    planner in the replay's namespace would not get it), so it is renamed to ``NS/planner_node``
    in a copy; the file itself when nothing needs it."""
    try:
        document = yaml.safe_load(params_path.read_text())
    except (OSError, yaml.YAMLError):
        return params_path      # read and refused before: file_parameters
    names = (PLANNER_NODE, f"/{PLANNER_NODE}")
    if not ns or not isinstance(document, dict) or not any(k in names for k in document):
        return params_path
    renamed = {f"{ns}/{PLANNER_NODE}" if k in names else k: v for k, v in document.items()}
    copy = Path(directory) / params_path.name
    copy.write_text(yaml.safe_dump(renamed, sort_keys=False))
    return copy


def _start_planner(params_path: Path, extra: Sequence[str], log: Any) -> subprocess.Popen:
    return subprocess.Popen(node_command(PLANNER_NODE, params_path, *extra), stdout=log,
                            stderr=subprocess.STDOUT, text=True)


def _live_setup(node: _ReplayNode, ns: str, params_path: Path, process: Any, log: Any,
                timeout: float) -> PlannerSetup:
    """The running planner's parameters (its parameter services also say it is up)."""
    client = AsyncParameterClient(node, f"{ns}/{PLANNER_NODE}")
    deadline = time.monotonic() + timeout
    while not client.wait_for_services(timeout_sec=0.2):
        if process is not None and process.poll() is not None:
            log.seek(0)
            lines = [line for line in log.read().splitlines() if line.strip()]
            raise BagError(params_path, f"planner_node exited with {process.returncode}: "
                                        f"{lines[-1] if lines else 'no output'}")
        if time.monotonic() > deadline:
            raise ReplayError(f"no planner_node in namespace '{ns or '/'}' after {timeout:g} s")
    names = core_names() + list(NODE_PARAMETERS)
    # Asked again every few seconds: a request sent while the server's side of a freshly
    # discovered service is still matching is lost (seen once in a CI run: no answer in 60 s).
    result = None
    while result is None:
        if time.monotonic() > deadline:
            raise ReplayError(f"planner_node in namespace '{ns or '/'}' did not report its "
                              f"parameters within {timeout:g} s")
        future = client.get_parameters(names)
        if node.wait(future.done, min(PARAMETER_RETRY, max(deadline - time.monotonic(), 0.1))):
            result = future.result()
    params = {name: _plain(parameter_value_to_python(value))
              for name, value in zip(names, result.values)}
    return planner_setup(params, params_path)


def _wait_for_trajectories(node: _ReplayNode, timeout: float) -> None:
    """Trajectories and cylinder commands go out just before their status, on other topics."""
    def complete() -> bool:
        planned = [s for s in node.outputs["/boom/plan_status"]
                   if s.level == DiagnosticStatus.OK]
        cylinders = [s for s in planned if status_values(s).get("cylinder_commands") == "yes"]
        return len(node.outputs["/boom/joint_trajectory"]) >= len(planned) and \
            len(node.outputs["/boom/cylinder_commands"]) >= len(cylinders)

    node.wait(complete, timeout)
