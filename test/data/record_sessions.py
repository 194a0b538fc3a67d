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

r"""Record the planner sessions shipped in test/data/ (rosbag2, MCAP, zstd chunks).

Each session runs the project's own tools as a user would: ``planner_node`` and ``boom_sim_node``
(cylinder mode, ``time_scale`` 25, joint states at 10 Hz) with one parameter file, ``boom-bag
record`` on the planner's inputs and outputs, and the remote controller's logic
(:class:`boom_planner.nodes.remote_controller.RemoteController`) sending goals, waiting for each
plan status and for the simulated outlet to settle.  The parameter file is stored in the bag
directory as ``params.yaml``, where ``boom-bag replay`` finds it.

Sessions:

``section6``
    the paper's Section 6 goal (45.5, 0, 1.5) m from the folded transport pose (a 191 s
    unfolding, 298 trajectory points);
``obstacles``
    from a deployed pose (``DEPLOYED``), two obstacles (a box and a sphere, ``boom/obstacles``
    markers with ``clearance=1.0``), then three goals around them (the first needs a
    via-point);
``bad_inputs``
    from the deployed pose, a NaN goal, a goal in the wrong frame, one beyond the reach, one
    while the joint states are stale (the sim paused with SIGSTOP until the planner shows no
    boom), a stop, a goal while stopped, a resume and a goal that is planned;
``continuous``
    the continuous-control features (issue 15) at ``time_scale`` 4 from the deployed pose: a
    goal, a re-target 1.5 s (wall) into its motion (``handover_lead_s`` 1.0), and 1.2 s after
    that plan is out (the boom follows it) a 1 s tip jog at 20 Hz ending with a zero twist;
    then until the boom rests.

Run from the repository root (on a ROS domain of your own: recording hears every publisher on
it)::

    ROS_DOMAIN_ID=42 ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \\
        .venv/bin/python test/data/record_sessions.py [--out test/data] [SESSION ...]

Existing bags of the named sessions are replaced.  Re-record after a deliberate change of the
planner's behaviour (the replay tests then compare against the new plans).  The plans themselves
are deterministic (seed 0 in params.yaml); the exact joint states they start from depend on the
sim's timing, so a re-recording differs in the last digits.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

from boom_planner import reproducible

reproducible.pin()      # (before numpy, here and in the nodes: the bags replay on any x86-64)

import rclpy  # noqa: E402
import yaml  # noqa: E402
from rclpy.duration import Duration  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

from boom_planner.bag.session import INPUTS, OUTPUTS, PARAMS_NAME  # noqa: E402
from boom_planner.ros.topics import TOPICS  # noqa: E402
from boom_planner.ros.processes import node_command, stop_process  # noqa: E402
from boom_planner.nodes.remote_controller import RemoteController  # noqa: E402

HERE = Path(__file__).resolve().parent
PAPER_GOAL = (45.5, 0.0, 1.5)
TIME_SCALE = 25.0
#: Recorded beside the planner's inputs and outputs (a replay does not compare them).
STATE_TOPICS = ("/boom/planner_state", "/boom/stopped", "/boom/execution")
SIM_PARAMS = ("-p", f"time_scale:={TIME_SCALE}", "-p", "state_rate_hz:=10.0")
#: The continuous session: a slower sim (the re-target must come while the boom moves) and a
#: handover lead that a plan on a loaded machine meets.
CONTINUOUS_SIM = ("-p", "time_scale:=4.0", "-p", "state_rate_hz:=10.0")
CONTINUOUS_PARAMS = {"seed": 0, "handover_lead_s": 1.0}
#: A deployed, in-limits start (deg): later goals are short moves, so the bags stay small.
DEPLOYED = (0.0, 70.0, 120.0, 160.0, 170.0, 170.0)   # deg: opened, every arm above the ground
DEADLINE = 60.0


class Session:
    """The nodes, the recorder and a remote for one recording."""

    def __init__(self, bag: Path, params: Path, pose_deg: tuple[float, ...] | None = None,
                 sim_params: tuple[str, ...] = SIM_PARAMS) -> None:
        self.bag = bag
        self.params = params
        pose = ("-p", f"initial_pose_deg:={list(pose_deg)}") if pose_deg else ()
        # The recorder first: when it cannot start, no nodes are left running.  boom-bag is
        # the console script next to this interpreter (the venv's bin need not be on PATH).
        beside = Path(sys.executable).with_name("boom-bag")
        self.recorder = subprocess.Popen(
            [str(beside) if beside.exists() else "boom-bag", "record", "-o", str(bag),
             "--compression", "zstd", "--topics", *INPUTS, *OUTPUTS, *STATE_TOPICS])
        self.planner = subprocess.Popen(node_command("planner_node", params))
        self.sim = subprocess.Popen(node_command("boom_sim_node", params, *sim_params, *pose))
        self.remote = RemoteController("record_sessions_remote")
        self.obstacles_pub = self.remote.create_publisher(
            MarkerArray, "/boom/obstacles", TOPICS["/boom/obstacles"].qos)
        self.boom_shown: bool | None = None
        self.remote.create_subscription(MarkerArray, "/boom/markers", self._on_markers,
                                        TOPICS["/boom/markers"].qos)

    def _on_markers(self, msg: MarkerArray) -> None:
        self.boom_shown = any(m.ns == "boom" and m.action == Marker.ADD for m in msg.markers)

    def until(self, condition: Callable[[], bool], what: str, timeout: float = DEADLINE) -> None:
        if not self.remote.spin_until(condition, timeout):
            raise SystemExit(f"record_sessions: timeout waiting for {what}")

    def start(self) -> None:
        """Wait until planner, sim and recorder are up and the recorder hears every planner
        topic that has a publisher (it subscribes to a topic once it sees one)."""
        missing = self.remote.wait_ready(DEADLINE)
        if missing:
            raise SystemExit(f"record_sessions: not ready: {missing}")

        def recorded(name: str) -> bool:
            if not self.remote.get_publishers_info_by_topic(name):
                return True
            infos = self.remote.get_subscriptions_info_by_topic(name)
            return any(i.node_name == "boom_bag_recorder" for i in infos)

        self.until(lambda: all(recorded(n) for n in INPUTS + OUTPUTS),
                   "the recorder to subscribe to every published planner topic")
        # A subscription on the graph is not yet matched with its publishers: give the
        # recorder's a second to match and record joint states before the first goal (else the
        # bag holds goals the planner answered from states it does not hold).
        self.remote.spin_until(lambda: False, 1.0)

    def goal(self, xyz: tuple[float, float, float], frame: str = "boom_base") -> str:
        """A goal the planner should refuse: publish it, wait for its status."""
        stamp = self.remote.publish_goal(xyz, frame)
        self.until(lambda: self.remote.status_of(stamp) is not None, f"status of goal {xyz}")
        print(f"  goal {xyz} in {frame}: {self.remote.status_of(stamp).message}")
        return stamp

    def go(self, xyz: tuple[float, float, float]) -> None:
        """A goal the planner should plan: wait until the sim's outlet has settled there."""
        outcome = self.remote.go(xyz, timeout=180.0)
        print(f"  goal {xyz}: {outcome.describe()}")
        if outcome.code != 0:
            raise SystemExit(f"record_sessions: goal {xyz} failed: {outcome.message}")

    def obstacles(self, markers: list[Marker]) -> None:
        self.obstacles_pub.publish(MarkerArray(markers=markers))
        self.obstacles_pub.wait_for_all_acked(Duration(seconds=5.0))

    def close(self) -> None:
        self.remote.destroy_node()
        self.recorder.send_signal(signal.SIGINT)
        self.recorder.wait(timeout=DEADLINE)
        for process in (self.planner, self.sim):
            stop_process(process)
        if self.recorder.returncode != 0:
            raise SystemExit(f"record_sessions: boom-bag record exited with "
                             f"{self.recorder.returncode}")
        shutil.copy(self.params, self.bag / PARAMS_NAME)


def obstacle(ns: str, mid: int, kind: int, position: tuple[float, float, float],
             scale: tuple[float, float, float]) -> Marker:
    m = Marker(ns=ns, id=mid, type=kind, action=Marker.ADD, text="clearance=1.0")
    m.header.frame_id = "boom_base"
    m.pose.position.x, m.pose.position.y, m.pose.position.z = position
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = scale
    return m


def section6(s: Session) -> None:
    s.go(PAPER_GOAL)


def obstacles(s: Session) -> None:
    s.obstacles([obstacle("site", 1, Marker.CUBE, (30.0, 10.0, 4.0), (4.0, 4.0, 8.0)),
                 obstacle("site", 2, Marker.SPHERE, (32.0, -10.0, 16.0), (5.0, 5.0, 5.0))])
    for goal in ((33.0, 14.0, 4.0), (38.0, 4.0, 12.0), (36.0, -4.0, 14.0)):
        s.go(goal)


def bad_inputs(s: Session) -> None:
    s.goal((math.nan, 0.0, 10.0))
    s.goal((30.0, 0.0, 10.0), frame="world")
    s.goal((60.0, 0.0, 0.0))
    s.sim.send_signal(signal.SIGSTOP)       # no joint states: they go stale in the planner
    try:
        s.until(lambda: s.boom_shown is False, "the planner to show no boom (stale state)")
        s.goal((30.0, 0.0, 10.0))
    finally:
        s.sim.send_signal(signal.SIGCONT)
    s.until(lambda: s.boom_shown is True, "fresh joint states again")
    s.remote.send_empty("stop")
    s.goal((30.0, 0.0, 10.0))
    s.remote.send_empty("resume")
    s.go((34.0, 0.0, 10.0))           # a short move from the deployed pose


def continuous(s: Session) -> None:
    first = s.remote.publish_goal((12.0, 34.0, 12.0))
    s.until(lambda: s.remote.status_of(first) is not None, "the first goal's status")
    print(f"  goal 1: {s.remote.status_of(first).message}")
    s.remote.spin_until(lambda: False, 1.5)             # into the motion
    second = s.remote.publish_goal((34.0, 6.0, 12.0))
    s.until(lambda: s.remote.status_of(second) is not None, "the re-target's status")
    status = s.remote.status_of(second)
    handover = next((v.value for v in status.values if v.key == "handover"), "?")
    print(f"  re-target: {status.message} (handover {handover})")
    if handover != "moving":
        raise SystemExit("record_sessions: the re-target was not planned while moving")
    s.remote.spin_until(lambda: False, 1.2)             # past the handover: on the new plan
    outcome = s.remote.jog((0.0, 0.0, 0.15), (0.0, 0.0, 0.0), "boom_cylindrical", 1.0)
    print(f"  jog: {outcome.describe()}")


#: name -> (what happens, the sim's initial pose or None for the transport pose, the sim's
#: parameters, the planner's parameters)
SESSIONS: dict[str, tuple[Callable[[Session], Any], tuple[float, ...] | None,
                          tuple[str, ...], dict[str, Any]]] = {
    "section6": (section6, None, SIM_PARAMS, {"seed": 0}),
    "obstacles": (obstacles, DEPLOYED, SIM_PARAMS, {"seed": 0}),
    "bad_inputs": (bad_inputs, DEPLOYED, SIM_PARAMS, {"seed": 0}),
    "continuous": (continuous, DEPLOYED, CONTINUOUS_SIM, CONTINUOUS_PARAMS)}


def write_params(path: Path, params: dict[str, Any] | None = None) -> None:
    path.write_text("# Planner parameters of a recorded session (over config/boom_46m.yaml).\n"
                    + yaml.safe_dump({"planner_node": {"ros__parameters": params or {"seed": 0}}},
                                     sort_keys=False))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sessions", nargs="*", metavar="SESSION",
                        help=f"any of {', '.join(SESSIONS)} (default all)")
    parser.add_argument("--out", type=Path, default=HERE, help="directory of the bags")
    args = parser.parse_args(argv)
    unknown = [name for name in args.sessions if name not in SESSIONS]
    if unknown:
        parser.error(f"unknown session(s) {', '.join(unknown)}; choose from {', '.join(SESSIONS)}")
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"record_sessions: ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')}")
    rclpy.init()
    try:
        for name in args.sessions or list(SESSIONS):
            bag = args.out / name
            if bag.exists():
                shutil.rmtree(bag)
            params = args.out / f".{name}_params.yaml"
            scenario, pose, sim_params, planner_params = SESSIONS[name]
            write_params(params, planner_params)
            began = time.monotonic()
            print(f"{name}:")
            session = Session(bag, params, pose, sim_params)
            try:
                session.start()
                scenario(session)
            finally:
                session.close()
                params.unlink()
            size = sum(f.stat().st_size for f in bag.iterdir())
            print(f"  -> {bag} ({size / 1024:.0f} KiB) in {time.monotonic() - began:.1f} s")
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
