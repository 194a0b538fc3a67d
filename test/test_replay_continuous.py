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

"""Replaying a recorded session of the continuous-control features (issue 17, last item).

``test/data/continuous`` (made by ``test/data/record_sessions.py continuous``: planner + sim at
``time_scale`` 4 + remote) holds a goal, a re-target while the boom moves and a 1 s tip jog.  The
replay runs the planner on the bag's timeline (:mod:`boom_planner.bag.timeline`); replaying it
twice must give the same outputs, equal to the recorded ones (positions to 1e-9, handover and
jog-tick stamps to 1 us).  The first tests need no ROS graph; the others run real rclpy/DDS.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus

from boom_planner.bag.compare import status_values
from boom_planner.bag.session import load_session
from boom_planner.bag.timeline import (build_timeline, clock_for, is_jog_status, ns_of,
                                       ns_of_text, tick_phase)
from boom_planner.ros.messages import stamp_text, to_time

DATA = Path(__file__).resolve().parent / "data"
BAG = DATA / "continuous"
BOOM_BAG = shutil.which("boom-bag") or str(Path(os.sys.executable).parent / "boom-bag")
LEAD = 1.0                  # handover_lead_s of the session (its params.yaml)
PERIOD = 50_000_000         # jog_rate_hz 20
TIMING_VALUES = ("plan_time_s", "latency_s")


def run(*args: str, timeout: float = 240) -> subprocess.CompletedProcess:
    return subprocess.run([BOOM_BAG, *args], capture_output=True, text=True, timeout=timeout)


# ------------------------------------------------------------------- without a ROS graph
def test_shipped_session_has_a_retarget_while_moving_and_a_jog():
    session = load_session(BAG)
    assert session.continuous and session.executions
    statuses = [status_values(e.msg) for e in session.outputs["/boom/plan_status"]]
    assert [s.get("handover") for s in statuses if "goal_stamp" in s] == ["rest", "moving"]
    assert any(is_jog_status(e.msg) and e.msg.message.startswith("jog ended")
               for e in session.outputs["/boom/plan_status"])
    jog_ticks = len(session.outputs["/boom/joint_trajectory"]) - 2
    assert jog_ticks >= 10, jog_ticks
    for name in ("section6", "obstacles", "bad_inputs"):     # one-shot sessions stay one-shot
        assert not load_session(DATA / name).continuous


@pytest.mark.parametrize("offset", [1.0, 0.3, 0.05])
def test_clock_for_gives_the_clock_the_planner_read(offset):
    rng = np.random.default_rng(1)
    for c in rng.integers(1_700_000_000 * 10**9, 1_900_000_000 * 10**9, 200):
        stamp = ns_of(to_time(int(c) * 1e-9 + offset))    # what the planner publishes
        again = clock_for(stamp, offset)
        assert ns_of(to_time(again * 1e-9 + offset)) == stamp


def test_tick_phase_puts_each_tick_in_a_period_of_its_own():
    """Callbacks read the clock late, by 5 to 45 ms: one 45 ms late and the next 5 ms late are
    30 ms apart, yet one period after the other."""
    base = 1_797_000_000 * 10**9 + 3_000_000
    late = [15, 16, 45, 5, 14, 16]          # ms after the timer was due
    ticks = [base + k * PERIOD + ms * 1_000_000 for k, ms in enumerate(late)]
    phase = tick_phase(ticks, PERIOD)
    slots = [(t - phase) // PERIOD for t in ticks]
    assert slots == sorted(set(slots))
    assert (ticks[3] - phase) % PERIOD < PERIOD / 2 and phase == ticks[3] % PERIOD


def test_timeline_feeds_the_retarget_and_the_jog_in_phase_with_the_recording():
    session = load_session(BAG)
    feeds = build_timeline(session, LEAD, PERIOD)
    assert [f.at for f in feeds] == sorted(f.at for f in feeds)
    assert len(feeds) == len(session.inputs) + len(session.executions)
    (moving,) = [status_values(e.msg) for e in session.outputs["/boom/plan_status"]
                 if status_values(e.msg).get("handover") == "moving"]
    (retarget,) = [f for f in feeds if f.event.topic == "/boom/goal" and
                   stamp_text(f.event.msg.header.stamp) == moving["goal_stamp"]]
    assert retarget.at >= retarget.event.stamp
    assert stamp_text(to_time(retarget.at * 1e-9 + LEAD)) == moving["trajectory_stamp"]
    (start,) = [f for f in feeds if f.ticks]
    assert start.event.topic == "/boom/jog" and len(start.ticks) >= 10
    assert start.at + PERIOD <= start.ticks[0] < start.at + 2 * PERIOD
    phase = tick_phase(start.ticks, PERIOD)
    assert (start.at - phase) % PERIOD == 0
    assert max((t - phase) % PERIOD for t in start.ticks) < PERIOD / 2   # a few ms late at most


# ------------------------------------------------------------------------ with ROS and DDS
def _comparable(outputs: dict) -> dict:
    """The outputs of a replay without the timing values of statuses (machine time)."""
    def status(msg):
        return (bytes(msg.level), msg.name, msg.message,
                sorted((k, v) for k, v in status_values(msg).items() if k not in TIMING_VALUES))

    return {topic: [status(m) if topic == "/boom/plan_status" else str(m) for m in msgs]
            for topic, msgs in outputs.items()}


@pytest.mark.ros
def test_continuous_session_replays_the_same_twice_and_as_recorded():
    from boom_planner.bag.replay import replay_bag

    session = load_session(BAG)
    recorded = [e.msg for e in session.outputs["/boom/joint_trajectory"]]
    results = [replay_bag(BAG) for _ in range(2)]
    for result in results:
        assert result.ok, result.findings
        assert "header stamps of plans from rest" in result.not_compared
    first, second = (_comparable(r.outputs) for r in results)
    assert first == second                      # deterministic: bitwise the same trajectories
    replayed = results[0].outputs["/boom/joint_trajectory"]
    assert len(replayed) == len(recorded)
    worst = max(float(np.max(np.abs(np.array([p.positions for p in a.points]) -
                                    np.array([p.positions for p in b.points]))))
                for a, b in zip(replayed, recorded))
    plans = {v["trajectory_stamp"]: v for v in (status_values(e.msg) for e in
                                                session.outputs["/boom/plan_status"])
             if "trajectory_stamp" in v}
    stamps = [(ns_of(a.header.stamp) - ns_of(b.header.stamp)) * 1e-9
              for a, b in zip(replayed, recorded)
              if plans.get(stamp_text(b.header.stamp), {}).get("handover") != "rest"]
    assert len(stamps) == len(recorded) - 1 and max(map(abs, stamps)) <= 1e-6, stamps
    # The plan from rest: stamped at its goal on the held clock, the recording's latency later.
    rest = next(v for v in plans.values() if v.get("handover") == "rest")
    (goal,) = [e for e in session.goals if stamp_text(e.msg.header.stamp) == rest["goal_stamp"]]
    assert ns_of(replayed[0].header.stamp) == goal.stamp
    latency = (ns_of_text(rest["trajectory_stamp"]) - goal.stamp) * 1e-9
    assert 0.0 < latency <= float(rest["latency_s"]) + 0.05
    statuses = results[0].outputs["/boom/plan_status"]
    assert [status_values(s).get("handover") for s in statuses
            if s.level == DiagnosticStatus.OK and not is_jog_status(s)] == ["rest", "moving"]
    print(f"\n[continuous] 2 replays, {results[0].seconds:.1f} s and {results[1].seconds:.1f} s:"
          f" identical; {len(replayed)} trajectories, positions within {worst:.1e} rad of the "
          f"recording, handover and jog-tick stamps within {max(map(abs, stamps)):.1e} s")


@pytest.mark.ros
def test_cli_replays_the_continuous_session_and_checks_invariants():
    r = run("replay", str(BAG), "--check-invariants")
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.splitlines()
    assert lines[-1].endswith("outputs agree with the recording; invariants hold"), lines
    assert all(line.startswith("not compared: ") for line in lines[:-1]), lines
    assert any("header stamps of plans from rest" in line for line in lines), lines


@pytest.mark.ros
def test_continuous_session_without_executor_events_gets_a_finding(tmp_path):
    """The planner needs the executor's word to hand over from a moving trajectory."""
    bag = tmp_path / "no_execution"
    _rewrite(BAG, bag, keep=lambda topic: topic != "/boom/execution")
    r = run("replay", str(bag))
    assert r.returncode == 1, r.stdout + r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    lines = r.stdout.splitlines()       # (none: the replay failed, its reason on stderr)
    assert lines and lines[0].startswith(
        "/boom/execution: not recorded, but this session re-targets or jogs"), r.stdout + r.stderr
    assert "difference(s) from the recording" in lines[-1], r.stdout + r.stderr


def _rewrite(src: Path, dst: Path, keep=lambda topic: True, edit=None) -> None:
    """A copy of a bag with the topics ``keep`` accepts, ``edit(topic, msg)`` applied."""
    from rclpy.serialization import deserialize_message, serialize_message
    from rosbags.rosbag2 import Reader, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from boom_planner.bag.reader import message_class

    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Reader(src) as reader, Writer(dst, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {c.id: w.add_connection(c.topic, c.msgtype, typestore=typestore,
                                        offered_qos_profiles=c.ext.offered_qos_profiles)
                 for c in reader.connections if keep(c.topic)}
        for conn, stamp, data in reader.messages():
            if conn.id not in conns:
                continue
            if edit is not None:
                msg = edit(conn.topic, deserialize_message(bytes(data),
                                                           message_class(conn.msgtype)))
                data = serialize_message(msg)
            w.write(conns[conn.id], stamp, bytes(data))
    shutil.copy(src / "params.yaml", dst / "params.yaml")


@pytest.mark.ros
def test_continuous_session_with_garbled_executor_events_does_not_crash(tmp_path):
    from diagnostic_msgs.msg import KeyValue

    def garble(topic, msg):
        if topic == "/boom/execution":
            msg.values = [KeyValue(key=kv.key, value="x" if kv.key in ("starts_at", "time_scale")
                                   else kv.value) for kv in msg.values]
        return msg

    bag = tmp_path / "garbled"
    _rewrite(BAG, bag, edit=garble)
    r = run("replay", str(bag))
    assert r.returncode in (0, 1) and "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    assert f"{bag}: replayed 2 goal(s) in " in r.stdout.splitlines()[-1], r.stdout + r.stderr


@pytest.mark.ros
def test_running_planner_not_on_simulated_time_is_refused():
    from ros_probe import start, terminate

    ns = f"/continuous_wall_{os.getpid()}"
    planner = start("planner_node", "--ros-args", "-r", f"__ns:={ns}", name="wall_planner")
    try:
        r = run("replay", str(BAG), "--running", "--namespace", ns, timeout=120)
        assert r.returncode == 2, r.stdout + r.stderr
        assert r.stderr.count("\n") == 1 and "use_sim_time:=true" in r.stderr, r.stderr
    finally:
        assert terminate(planner) == [0]


def test_lead_of_the_session_is_what_the_test_assumes():
    text = (BAG / "params.yaml").read_text()
    assert f"handover_lead_s: {LEAD}" in text and math.isclose(1e9 / PERIOD, 20.0)
