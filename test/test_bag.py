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

"""boom-bag: record / play / info against real rclpy + Fast DDS, on an isolated ROS domain.

The ROS domain and localhost-only discovery come from ``conftest.py``.  The recorder and player
run as the installed ``boom-bag`` console script, in subprocesses, as a user would start them.
Discovery is awaited with ``get_subscription_count()`` deadlines, never blind sleeps.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_msgs.msg import Empty
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

from boom_planner.bag import TOPICS, BagError, BagPlayer, BagRecorder, bag_info, read_messages
from boom_planner.bag.reader import message_class
from boom_planner.bag.qos import to_bag_qos

pytestmark = pytest.mark.ros

BOOM_BAG = shutil.which("boom-bag") or str(Path(os.sys.executable).parent / "boom-bag")
JAZZY = get_typestore(Stores.ROS2_JAZZY)
DEADLINE = 15.0


# --------------------------------------------------------------------------------- helpers
@pytest.fixture(scope="module")
def node():
    rclpy.init()
    n = rclpy.create_node("test_bag")
    try:
        yield n
    finally:
        n.destroy_node()
        rclpy.try_shutdown()


def spin_for(node, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.02)


def wait_matched(pubs, timeout: float = DEADLINE) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if all(p.get_subscription_count() > 0 for p in pubs):
            return
        time.sleep(0.02)
    lonely = [p.topic_name for p in pubs if p.get_subscription_count() == 0]
    raise AssertionError(f"recorder never subscribed to {lonely}")


def publishers(node, names):
    return {
        n: node.create_publisher(message_class(TOPICS[n].msgtype), n, TOPICS[n].qos)
        for n in names
    }


def start_recorder(bag: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [BOOM_BAG, "record", "-o", str(bag), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def run(*args: str, timeout: float = 30) -> subprocess.CompletedProcess:
    return subprocess.run(
        [BOOM_BAG, *args], capture_output=True, text=True, timeout=timeout
    )


def goal(i: int) -> PointStamped:
    m = PointStamped()
    m.header.frame_id = "world"
    m.header.stamp.sec = 100 + i
    m.point.x, m.point.y, m.point.z = float(i), 2.0 * i, 10.0 + i
    return m


def joint_state(i: int) -> JointState:
    return JointState(
        name=[f"j{k}" for k in range(6)], position=[0.1 * i + k for k in range(6)]
    )


def markers() -> MarkerArray:
    return MarkerArray(markers=[Marker(ns="obstacles", id=k, type=Marker.CUBE) for k in range(3)])


def trajectory() -> JointTrajectory:
    t = JointTrajectory(joint_names=["slew", "arm1"])
    t.points = [JointTrajectoryPoint(positions=[0.0, 0.5 * k]) for k in range(4)]
    return t


def status(i: int) -> DiagnosticStatus:
    return DiagnosticStatus(
        level=DiagnosticStatus.OK, name="planner", message=f"step {i}",
        values=[KeyValue(key="iter", value=str(i))],
    )


def mcap_channel_metadata(path: Path) -> dict[str, dict[str, str]]:
    """``{topic: {key: value}}`` of an MCAP file's channels, read by rosbags' MCAP reader."""
    from io import BytesIO

    from rosbags.rosbag2.storage_mcap import read_string

    with Reader(path) as raw:
        channels = raw.storage.channels.values()
        result = {}
        for channel in channels:
            bio, entries = BytesIO(channel.metadata), {}
            while bio.tell() < len(channel.metadata):
                key = read_string(bio)
                entries[key] = read_string(bio)
            result[channel.topic] = entries
    return result


def write_bag(path: Path, entries, storage=StoragePlugin.MCAP, extra_types=()):
    """A bag written directly with rosbags: entries = [(topic, msgtype, t_ns, msg_or_bytes)]."""
    with Writer(path, version=9, storage_plugin=storage) as w:
        conns = {}
        for topic, msgtype, _, _ in entries:
            if topic in conns:
                continue
            spec = TOPICS.get(topic)
            offered = [to_bag_qos(spec.qos)] if spec else []
            if msgtype in extra_types:
                conns[topic] = w.add_connection(
                    topic, msgtype, msgdef="int32 x\n", rihs01="RIHS01_" + "0" * 64,
                    offered_qos_profiles=offered,
                )
            else:
                conns[topic] = w.add_connection(
                    topic, msgtype, typestore=JAZZY, offered_qos_profiles=offered
                )
        for topic, _, stamp, msg in entries:
            data = msg if isinstance(msg, bytes) else serialize_message(msg)
            w.write(conns[topic], stamp, data)


# ---------------------------------------------------------------------------------- record
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_record_session_metadata_and_contents(node, tmp_path, storage):
    names = ["/boom/goal", "/joint_states", "/boom/markers", "/boom/joint_trajectory",
             "/boom/plan_status"]
    pubs = publishers(node, names)
    pubs["/boom/markers"].publish(markers())  # latched: published before the recorder exists
    n_goal, n_js, n_status = 3, 4, 2
    total = 1 + n_goal + n_js + 1 + n_status
    bag = tmp_path / "session"
    proc = start_recorder(bag, "--storage", storage, "--topics", *names,
                          "--max-messages", str(total), "--duration", "30")
    try:
        wait_matched(pubs.values())
        t0 = time.monotonic()
        for i in range(max(n_goal, n_js)):
            if i < n_goal:
                pubs["/boom/goal"].publish(goal(i))
            if i < n_js:
                pubs["/joint_states"].publish(joint_state(i))
            time.sleep(0.02)
        pubs["/boom/joint_trajectory"].publish(trajectory())
        for i in range(n_status):
            pubs["/boom/plan_status"].publish(status(i))
        out, err = proc.communicate(timeout=DEADLINE)
        elapsed = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, err
    assert f"wrote {total} messages" in out, (out, err)
    print(f"\n[{storage}] recorded {total} msgs in {elapsed:.2f}s")

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9  # Jazzy's rosbag2 (0.26) metadata version
    assert meta["ros_distro"] == "jazzy"
    storage_file = bag / meta["relative_file_paths"][0]
    if storage == "mcap":    # Jazzy's MCAPStorage::create_topic: both entries on every channel
        hashes = {topic: entries["topic_type_hash"]
                  for topic, entries in mcap_channel_metadata(storage_file).items()}
        assert hashes == {n: JAZZY.hash_rihs01(TOPICS[n].msgtype) for n in names}
        data = storage_file.read_bytes()    # the 'rosbag2' metadata record (not compressed)
        assert b"ros_distro: jazzy" in data and b"ros_distro: rosbags" not in data
    else:
        import sqlite3
        with sqlite3.connect(storage_file) as db:
            assert db.execute("SELECT ros_distro FROM schema").fetchall() == [("jazzy",)]
    assert meta["storage_identifier"] == storage
    assert meta["message_count"] == total
    assert meta["relative_file_paths"] == [f"session.{'mcap' if storage == 'mcap' else 'db3'}"]
    assert (bag / meta["relative_file_paths"][0]).is_file()
    assert meta["duration"]["nanoseconds"] > 0
    assert meta["starting_time"]["nanoseconds_since_epoch"] > 1_600_000_000 * 10**9
    topics = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    assert set(topics) == set(names)
    for name, entry in topics.items():
        tm = entry["topic_metadata"]
        assert tm["type"] == TOPICS[name].msgtype
        assert tm["serialization_format"] == "cdr"
        assert tm["type_description_hash"] == JAZZY.hash_rihs01(tm["type"])
        # ... and equal to the hash the real Jazzy typesupport advertises on the graph
        (info,) = node.get_publishers_info_by_topic(name)
        assert tm["type_description_hash"] == str(info.topic_type_hash)
        (qos,) = tm["offered_qos_profiles"]  # v9: a YAML list of dicts, names not numbers
        assert qos["history"] == "unknown" and qos["depth"] == 0  # as Jazzy records it
        assert qos["deadline"] == {"sec": 9223372036, "nsec": 854775807}
        assert qos["liveliness"] == "automatic"
        want_rel = TOPICS[name].qos.reliability.name.lower()
        want_dur = TOPICS[name].qos.durability.name.lower()
        assert (qos["reliability"], qos["durability"]) == (want_rel, want_dur)
    # REP 2003: sensor data is published reliable (and subscribed best effort)
    assert topics["/joint_states"]["topic_metadata"]["offered_qos_profiles"][0][
        "reliability"] == "reliable"
    assert topics["/boom/markers"]["topic_metadata"]["offered_qos_profiles"][0][
        "durability"] == "transient_local"
    counts = {n: topics[n]["message_count"] for n in names}
    assert counts == {"/boom/goal": n_goal, "/joint_states": n_js, "/boom/markers": 1,
                      "/boom/joint_trajectory": 1, "/boom/plan_status": n_status}

    got = list(read_messages(bag))
    stamps = [s for _, _, s, _ in got]
    assert stamps == sorted(stamps)
    by_topic = {}
    for topic, msgtype, _, msg in got:
        assert msgtype == TOPICS[topic].msgtype
        by_topic.setdefault(topic, []).append(msg)
    assert by_topic["/boom/goal"] == [goal(i) for i in range(n_goal)]
    assert by_topic["/joint_states"] == [joint_state(i) for i in range(n_js)]
    assert by_topic["/boom/markers"] == [markers()]
    assert by_topic["/boom/joint_trajectory"] == [trajectory()]
    assert by_topic["/boom/plan_status"] == [status(i) for i in range(n_status)]

    info = run("info", str(bag))
    assert info.returncode == 0, info.stderr
    assert f"Storage id:        {storage}" in info.stdout
    assert f"Messages:          {total}" in info.stdout
    assert ("Topic: /boom/markers | Type: visualization_msgs/msg/MarkerArray | Count: 1 | "
            "Serialization Format: cdr | QoS: reliable/transient_local/unknown") in info.stdout
    for p in pubs.values():
        node.destroy_publisher(p)


@pytest.mark.parametrize("sig, storage", [(signal.SIGINT, "mcap"), (signal.SIGTERM, "sqlite3")])
def test_signal_leaves_readable_bag(node, tmp_path, sig, storage):
    pubs = publishers(node, ["/boom/goal", "/boom/stop"])
    bag = tmp_path / "interrupted"
    proc = start_recorder(bag, "--storage", storage, "--topics", "/boom/goal", "/boom/stop")
    try:
        wait_matched(pubs.values())
        for i in range(5):
            pubs["/boom/goal"].publish(goal(i))
        pubs["/boom/stop"].publish(Empty())
        for p in pubs.values():  # reliable: the recorder's reader has them all (Fast DDS acks
            p.wait_for_all_acked(rclpy.duration.Duration(seconds=5))  # within a heartbeat, 3 s)
        time.sleep(0.5)  # ...and its callback has had time to write them
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=DEADLINE)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, err
    assert "Traceback" not in err
    assert "wrote 6 messages" in out
    got = [(t, m) for t, _, _, m in read_messages(bag)]
    assert [m for t, m in got if t == "/boom/goal"] == [goal(i) for i in range(5)]
    assert [t for t, _ in got].count("/boom/stop") == 1
    assert bag_info(bag).message_count == 6
    for p in pubs.values():
        node.destroy_publisher(p)


def test_recorder_api_in_process(node, tmp_path):
    """BagRecorder used from code: spun in a thread while this process publishes."""
    pub = publishers(node, ["/boom/outlet"])["/boom/outlet"]
    rec = BagRecorder(tmp_path / "api", topics=["/boom/outlet"], max_messages=3)
    rec.start()
    thread = threading.Thread(target=rec.spin, kwargs={"duration": DEADLINE}, daemon=True)
    thread.start()
    try:
        wait_matched([pub])
        for i in range(3):
            pub.publish(goal(i))
            time.sleep(0.02)
        thread.join(DEADLINE)
    finally:
        rec.stop()
    assert rec.message_count == 3
    assert [m for _, _, _, m in read_messages(tmp_path / "api")] == [goal(i) for i in range(3)]
    node.destroy_publisher(pub)


# ------------------------------------------------------------------------------------ play
def test_play_timing_order_and_latched_qos(node, tmp_path):
    t0 = 1_700_000_000 * 10**9
    step = 200_000_000  # 0.2 s apart in the bag
    entries = [("/boom/obstacles", "visualization_msgs/msg/MarkerArray", t0, markers())]
    entries += [("/boom/goal", "geometry_msgs/msg/PointStamped", t0 + (i + 1) * step, goal(i))
                for i in range(5)]
    bag = tmp_path / "timed"
    write_bag(bag, entries)

    received = []
    subs = [
        node.create_subscription(PointStamped, "/boom/goal",
                                 lambda m: received.append((time.monotonic(), "goal", m)),
                                 TOPICS["/boom/goal"].qos),
        node.create_subscription(MarkerArray, "/boom/obstacles",
                                 lambda m: received.append((time.monotonic(), "obs", m)),
                                 TOPICS["/boom/obstacles"].qos),
    ]
    rate = 2.0
    proc = subprocess.Popen([BOOM_BAG, "play", str(bag), "--rate", str(rate),
                             "--wait-for-subscribers", "10"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        end = time.monotonic() + DEADLINE
        while time.monotonic() < end and len(received) < 6:
            rclpy.spin_once(node, timeout_sec=0.02)
        out, err = proc.communicate(timeout=DEADLINE)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for s in subs:
            node.destroy_subscription(s)
    assert proc.returncode == 0, err
    assert "published 6 messages" in out
    assert [k for _, k, _ in received] == ["obs"] + ["goal"] * 5
    assert [m for _, k, m in received if k == "goal"] == [goal(i) for i in range(5)]
    times = [t for t, _, _ in received]
    span = times[-1] - times[0]  # recorded 1.0 s -> 0.5 s at rate 2
    assert 0.3 < span < 1.5, span
    gaps = [b - a for a, b in zip(times, times[1:])]
    assert all(0.02 < g < 0.6 for g in gaps), gaps  # recorded 0.1 s each at rate 2


def test_player_api_offset_topics_and_qos(node, tmp_path):
    t0 = 1_700_000_000 * 10**9
    entries = [("/boom/goal", "geometry_msgs/msg/PointStamped", t0 + i * 100_000_000, goal(i))
               for i in range(6)]
    entries.append(("/boom/markers", "visualization_msgs/msg/MarkerArray", t0, markers()))
    entries.sort(key=lambda e: e[2])
    bag = tmp_path / "offset"
    write_bag(bag, entries, storage=StoragePlugin.SQLITE3)

    player = BagPlayer(bag, topics=["/boom/goal"], start_offset=0.25, rate=4.0,
                       wait_for_subscribers=10)
    assert player.topics == ["/boom/goal"]
    assert player.qos_for("/boom/goal").reliability == ReliabilityPolicy.RELIABLE
    latched = BagPlayer(bag, qos_from_bag=True)
    assert latched.qos_for("/boom/markers").durability == DurabilityPolicy.TRANSIENT_LOCAL

    received = []
    sub = node.create_subscription(PointStamped, "/boom/goal", received.append,
                                   TOPICS["/boom/goal"].qos)
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    def spin_until_three():
        end = time.monotonic() + DEADLINE
        while len(received) < 3 and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.02)

    spinner = threading.Thread(target=spin_until_three, daemon=True)
    spinner.start()
    try:
        assert player.play() == 3  # t = 0.3, 0.4, 0.5 s are >= the 0.25 s offset
        spinner.join(DEADLINE)
    finally:
        executor.remove_node(node)
        node.destroy_subscription(sub)
    assert received == [goal(i) for i in (3, 4, 5)]


# ------------------------------------------------------------------------------- bad input
def test_missing_path_and_bad_args(tmp_path):
    missing = tmp_path / "nope"
    for args in (["info", str(missing)], ["play", str(missing)]):
        r = run(*args)
        assert r.returncode == 2
        assert r.stderr.count("\n") == 1 and str(missing) in r.stderr, r.stderr
        assert "Traceback" not in r.stderr
    for args in (["play", "x", "--rate", "0"], ["record", "--max-messages", "-3"],
                 ["record", "--storage", "zip"], ["frobnicate"]):
        r = run(*args)
        assert r.returncode == 2, args
        assert r.stderr.startswith("boom-bag: error:") and r.stderr.count("\n") == 1, r.stderr
    (tmp_path / "exists").mkdir()
    r = run("record", "-o", str(tmp_path / "exists"))
    assert r.returncode == 2 and "already exists" in r.stderr, r.stderr
    with pytest.raises(BagError, match="no such bag"):
        list(read_messages(missing))


@pytest.mark.parametrize("storage", [StoragePlugin.MCAP, StoragePlugin.SQLITE3])
def test_truncated_bag(tmp_path, storage):
    bag = tmp_path / "cut"
    write_bag(bag, [("/boom/goal", "geometry_msgs/msg/PointStamped", 10**18 + i * 10**7, goal(i))
                    for i in range(200)], storage=storage)
    (data,) = [p for p in bag.iterdir() if p.name != "metadata.yaml"]
    with data.open("r+b") as f:
        f.truncate(data.stat().st_size // 2)
    for cmd in ("info", "play"):
        r = run(cmd, str(bag))
        assert r.returncode == 2, (cmd, r.stdout, r.stderr)
        assert r.stderr.count("\n") == 1 and str(bag) in r.stderr, r.stderr
        assert "Traceback" not in r.stderr
    with pytest.raises(BagError, match=str(bag)):
        list(read_messages(bag))


def test_unknown_type_and_missing_topic(tmp_path):
    bag = tmp_path / "odd"
    write_bag(bag, [("/boom/goal", "geometry_msgs/msg/PointStamped", 10**18, goal(0)),
                    ("/weird", "boom_test_msgs/msg/Nope", 10**18 + 1,
                     b"\x00\x01\x00\x00\x07\0\0\0")],
              extra_types={"boom_test_msgs/msg/Nope"})
    r = run("play", str(bag))
    assert r.returncode == 2
    assert str(bag) in r.stderr and "boom_test_msgs/msg/Nope" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1
    r = run("info", str(bag))  # info still describes it
    assert r.returncode == 0 and "boom_test_msgs/msg/Nope" in r.stdout
    r = run("play", str(bag), "--topics", "/boom/nothing_here")
    assert r.returncode == 2
    assert str(bag) in r.stderr and "/boom/nothing_here" in r.stderr, r.stderr
    # only the known topic: fine
    assert [t for t, *_ in read_messages(bag, ["/boom/goal"])] == ["/boom/goal"]
    with pytest.raises(BagError, match="not installed"):
        list(read_messages(bag))
    with pytest.raises(BagError, match="not in bag"):
        BagPlayer(bag, topics=["/nope"])


# ---------------------------------------------------------------------------------- replay
DATA = Path(__file__).resolve().parent / "data"
SESSIONS = ("section6", "obstacles", "bad_inputs")


def _record_sessions_module():
    """test/data/record_sessions.py, the generator of the shipped bags, as a module."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("record_sessions", DATA / "record_sessions.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def copy_bag(src: Path, dst: Path, edit=None, topics=None) -> None:
    """Rewrite a bag with rosbags (same connections and stamps, only ``topics`` if given);
    ``edit(topic, i, msg)`` may change the i-th message of a topic (returning the message)."""
    counts: dict[str, int] = {}
    with Reader(src) as reader, Writer(dst, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {c.id: w.add_connection(c.topic, c.msgtype, typestore=JAZZY,
                                        offered_qos_profiles=c.ext.offered_qos_profiles)
                 for c in reader.connections if topics is None or c.topic in topics}
        for conn, stamp, data in reader.messages():
            if conn.id not in conns:
                continue
            i = counts.get(conn.topic, 0)
            counts[conn.topic] = i + 1
            if edit is not None:
                msg = deserialize_message(bytes(data), message_class(conn.msgtype))
                edited = edit(conn.topic, i, msg)
                if edited is not None:
                    data = serialize_message(edited)
            w.write(conns[conn.id], stamp, bytes(data))
    shutil.copy(src / "params.yaml", dst / "params.yaml")


@pytest.mark.parametrize("session", SESSIONS)
def test_shipped_session_replays_equal_and_holds_invariants(session):
    bag = DATA / session
    assert bag_info(bag).size_bytes < 150 * 1024
    t0 = time.monotonic()
    r = run("replay", str(bag), "--check-invariants", timeout=240)
    elapsed = time.monotonic() - t0
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.splitlines()
    assert lines[-1].endswith("outputs agree with the recording; invariants hold"), lines
    assert all(line.startswith("not compared: ") for line in lines[:-1]), lines
    recorded = run("replay", str(bag), "--recorded")
    assert recorded.returncode == 0 and "invariants hold" in recorded.stdout, recorded.stdout
    print(f"\n[{session}] replay + invariants in {elapsed:.1f} s")


def test_shipped_sessions_cover_the_issue():
    """Section 6 goal from the transport pose; two obstacles; bad inputs, stale state, stop."""
    from boom_planner.bag.session import load_session

    def statuses(name):
        return [e.msg.message for e in load_session(DATA / name).outputs["/boom/plan_status"]]

    s6 = load_session(DATA / "section6")
    (goal,) = s6.goals
    assert (goal.msg.point.x, goal.msg.point.y, goal.msg.point.z) == (45.5, 0.0, 1.5)
    first_state = next(e.msg for e in s6.inputs if e.topic == "/joint_states")
    assert max(abs(v) for v in first_state.position) < 1e-6   # folded transport pose
    obstacles = load_session(DATA / "obstacles")
    (markers,) = [e.msg for e in obstacles.inputs if e.topic == "/boom/obstacles"]
    assert len(markers.markers) == 2 and len(obstacles.goals) == 3
    assert any("via-point" in m for m in statuses("obstacles"))
    bad = statuses("bad_inputs")
    for expected in ("non-finite", "frame 'world'", "beyond the", "stale", "stopped"):
        assert any(expected in m for m in bad), (expected, bad)
    assert bad[-1].startswith("reached")
    topics = [e.topic for e in load_session(DATA / "bad_inputs").inputs]
    assert topics.index("/boom/stop") < topics.index("/boom/resume")


def test_fresh_session_recorded_and_replayed(node, tmp_path):
    """The generator's Session (nodes + boom-bag record + remote) on a new scenario."""
    from boom_planner.bag.replay import replay_bag

    rs = _record_sessions_module()
    params = tmp_path / "params.yaml"
    rs.write_params(params)
    bag = tmp_path / "fresh"
    session = rs.Session(bag, params, rs.DEPLOYED)
    try:
        session.start()
        session.obstacles([rs.obstacle("t", 1, Marker.CYLINDER, (30.0, 6.0, 0.0),
                                       (3.0, 3.0, 6.0))])
        session.go((34.0, 0.0, 10.0))
        session.go((36.0, 4.0, 4.0))
    finally:
        session.close()
    assert (bag / "params.yaml").is_file()
    result = replay_bag(bag, check=True)
    assert result.ok, result.findings
    assert result.compared and result.goals == 2
    assert len(result.outputs["/boom/joint_trajectory"]) == 2
    print(f"\n[fresh] replay + invariants in {result.seconds:.1f} s")


def test_tampered_bag_names_topic_and_message(tmp_path):
    bag = tmp_path / "tampered"

    def edit(topic, i, msg):
        if topic == "/boom/joint_trajectory" and i == 1:
            msg.points[5].positions[2] += 0.01
            return msg
        return None

    copy_bag(DATA / "obstacles", bag, edit)
    r = run("replay", str(bag), timeout=240)
    assert r.returncode == 1, r.stdout + r.stderr
    lines = [line for line in r.stdout.splitlines() if not line.startswith("not compared: ")]
    assert lines[0].startswith("/boom/joint_trajectory[1]: point 5 positions[2] "), lines
    assert "vs recorded" in lines[0] and "diff 0.01" in lines[0], lines
    assert len(lines) == 2 and "1 difference(s) from the recording" in lines[1], lines


def test_compare_reports_each_kind_of_difference():
    from boom_planner.bag.compare import Tolerances, compare_outputs

    def status_msg(goal_id, stamp, message, level=DiagnosticStatus.OK, **values):
        values = {"goal_id": str(goal_id), "goal_stamp": f"{stamp}.000000000",
                  "plan_time_s": "0.1", **values}
        return DiagnosticStatus(level=level, name=f"planner_node: goal {goal_id}",
                                message=message,
                                values=[KeyValue(key=k, value=v) for k, v in values.items()])

    old = {"/boom/plan_status": [status_msg(1, 100, "reached", evaluations="856"), status_msg(
               2, 101, "joint states are stale: last one 0.72 s old", DiagnosticStatus.ERROR)],
           "/boom/joint_trajectory": [trajectory()], "/boom/cylinder_commands": [trajectory()]}
    # Same plans from a planner that had seen 4 goals before, with other timings and fewer
    # fitness evaluations (work, not a decision): no difference.
    same = {"/boom/plan_status": [status_msg(5, 100, "reached", plan_time_s="9.9",
                                             evaluations="766"),
                                  status_msg(6, 101, "joint states are stale: last one 3.10 s old",
                                             DiagnosticStatus.ERROR)],
            "/boom/joint_trajectory": [trajectory()], "/boom/cylinder_commands": [trajectory()]}
    assert compare_outputs(old, same, Tolerances()) == []
    other = trajectory()
    other.points[2].positions[1] += 1e-6
    new = {"/boom/plan_status": [status_msg(1, 100, "reached", position_error_m="0.5")],
           "/boom/joint_trajectory": [other], "/boom/cylinder_commands": [trajectory()]}
    lines = [str(d) for d in compare_outputs(old, new, Tolerances())]
    assert lines == [
        "/boom/joint_trajectory[0]: point 2 positions[1] 1.000001 vs recorded 1 (diff 1e-06)",
        "/boom/plan_status: 1 message(s) replayed, 2 recorded",
        "/boom/plan_status[0]: value position_error_m '0.5' vs recorded None",
    ]
    assert compare_outputs(old, {**old, "/boom/joint_trajectory": [other]},
                           Tolerances(value=1e-5)) == []


def test_invariants_catch_limits_collisions_and_goal_misses(tmp_path):
    from boom_planner.bag.replay import check_recorded

    def edited(name, change):
        bag = tmp_path / name
        copy_bag(DATA / "obstacles", bag, change)
        return [str(v) for v in check_recorded(bag)]

    def over_limit(topic, i, msg):
        if topic == "/boom/joint_trajectory" and i == 0:
            msg.points[3].positions[1] = 2.0   # arm_1 beyond 90 deg
            return msg
        return None

    def obstacle_on_path(topic, i, msg):
        if topic == "/boom/obstacles":
            msg.markers[0].pose.position.z = 30.0   # the box moved into the second path
            msg.markers[0].scale.x = msg.markers[0].scale.y = msg.markers[0].scale.z = 60.0
            return msg
        return None

    def miss(topic, i, msg):
        if topic == "/boom/goal" and i == 2:
            msg.point.x += 0.05
            return msg
        return None

    (line,) = edited("limit", over_limit)
    assert line.startswith("/boom/joint_trajectory[0]: goal (33, 14, 4): point 3 arm_1_joint at "
                           "114.592 deg is outside its limits [0, 90]"), line
    lines = edited("collide", obstacle_on_path)
    assert lines and all("not collision-free" in line and "marker/site/1" in line
                         for line in lines), lines
    (line,) = edited("miss", miss)
    assert line.startswith("/boom/joint_trajectory[2]: ") and "final outlet 0.05" in line, line
    r = run("replay", str(tmp_path / "miss"), "--recorded")
    assert r.returncode == 1 and r.stdout.startswith("invariant: /boom/joint_trajectory[2]")


def test_replay_bad_bags_and_arguments(tmp_path):
    def one_line_error(*args, code=2, naming=None):
        r = run("replay", *args)
        assert r.returncode == code, (args, r.stdout, r.stderr)
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
        if naming is not None:
            assert str(naming) in r.stderr, r.stderr
        return r.stderr

    cut = tmp_path / "cut"
    copy_bag(DATA / "section6", cut)
    (data,) = cut.glob("*.mcap")
    with data.open("r+b") as f:
        f.truncate(data.stat().st_size // 2)
    assert "truncated" in one_line_error(str(cut), naming=cut)
    odd = tmp_path / "odd"
    write_bag(odd, [("/boom/goal", "boom_test_msgs/msg/Nope", 10**18, b"\0\1\0\0\7\0\0\0")],
              extra_types={"boom_test_msgs/msg/Nope"})
    assert "boom_test_msgs/msg/Nope" in one_line_error(str(odd), naming=odd)
    no_goals = tmp_path / "no_goals"
    write_bag(no_goals, [("/joint_states", "sensor_msgs/msg/JointState", 10**18, joint_state(0))])
    assert "/boom/goal missing" in one_line_error(str(no_goals), "--check-invariants",
                                                  naming=no_goals)
    inputs_only = tmp_path / "inputs_only"
    write_bag(inputs_only, [("/boom/goal", "geometry_msgs/msg/PointStamped", 10**18, goal(0))])
    assert "no recorded outputs" in one_line_error(str(inputs_only), naming=inputs_only)
    assert "no recorded outputs" in one_line_error(str(inputs_only), "--recorded")
    bad_params = tmp_path / "bad.yaml"
    bad_params.write_text("planner_node:\n  ros__parameters: [1, 2]\n")
    one_line_error(str(DATA / "section6"), "--params-file", str(bad_params), naming=bad_params)
    one_line_error(str(DATA / "section6"), "--running", "--seed", "3")
    one_line_error(str(DATA / "section6"), "--plan-timeout", "0")


def test_replay_without_recorded_outputs_checks_invariants(tmp_path):
    """A bag of inputs only (as a remote + sim give): replayed, only the invariants checked."""
    from boom_planner.bag.session import INPUTS, OUTPUTS

    bag = tmp_path / "inputs_only"
    copy_bag(DATA / "obstacles", bag, topics=INPUTS)
    r = run("replay", str(bag), "--check-invariants", "--params-file",
            str(DATA / "obstacles" / "params.yaml"), timeout=240)
    assert r.returncode == 0, r.stdout + r.stderr
    assert re.fullmatch("".join(f"not compared: {t}: not recorded in the bag\n" for t in OUTPUTS)
                        + rf"{bag}: replayed 3 goal\(s\) in [0-9.]+ s: invariants hold\n",
                        r.stdout), r.stdout


# ------------------------------------------------------------------- one-shot goals recorded
GOAL_RUNS = 20
#: One-shot publishers alive at a time (each its own participant, like separate processes).
GOAL_BATCH = 4


def test_goal_sent_before_the_recorder_matched_is_recorded(tmp_path):
    """Item 1 of issue 17, GOAL_RUNS times against one running ``boom-bag record``: each run is
    a new DDS participant (its own rclpy Context, as a freshly started ``remote_controller``;
    GOAL_BATCH of them at a time) that publishes one goal with the table's goal QoS at once,
    before it can have matched the recorder (Fast DDS took one announcement period, ~3 s, to
    match a new participant in about half the runs here), then stays until the goal is
    acknowledged.  Goals are published reliable + transient_local (bounded depth) and the recorder
    subscribes transient_local
    when every publisher offers it, so each goal reaches the bag from the publisher's history."""
    bag_dir = tmp_path / "goals"
    recorder = start_recorder(bag_dir, "--topics", "/boom/goal")
    sent, unmatched = [], 0
    try:
        assert recorder.stdout.readline().startswith("recording to "), recorder.args
        for batch in range(0, GOAL_RUNS, GOAL_BATCH):
            remotes = []
            try:
                for run_index in range(batch, min(batch + GOAL_BATCH, GOAL_RUNS)):
                    context = rclpy.Context()
                    rclpy.init(context=context)
                    remote = rclpy.create_node(f"one_shot_remote_{run_index}",
                                               context=context)
                    pub = remote.create_publisher(PointStamped, "/boom/goal",
                                                  TOPICS["/boom/goal"].qos)
                    remotes.append((context, remote, pub))
                    unmatched += pub.get_subscription_count() == 0
                    pub.publish(goal(run_index))
                    sent.append(goal(run_index))
                end = time.monotonic() + 2 * DEADLINE
                for _, _, pub in remotes:
                    while pub.get_subscription_count() == 0 and time.monotonic() < end:
                        time.sleep(0.01)
                    assert pub.wait_for_all_acked(rclpy.duration.Duration(seconds=DEADLINE))
            finally:
                for context, remote, _ in remotes:
                    remote.destroy_node()
                    rclpy.shutdown(context=context)
        time.sleep(0.5)    # acked: in the recorder's reader; let its callback write it
        recorder.send_signal(signal.SIGINT)
        out, err = recorder.communicate(timeout=DEADLINE)
    finally:
        if recorder.poll() is None:
            recorder.kill()
            recorder.wait()
    assert recorder.returncode == 0 and "Traceback" not in err, err
    assert f"wrote {GOAL_RUNS} messages" in out, out + err
    got = [m for _, _, _, m in read_messages(bag_dir)]    # in order of arrival
    assert sorted(got, key=lambda m: m.header.stamp.sec) == sent
    print(f"\n{GOAL_RUNS} one-shot goals, {GOAL_RUNS} recorded; {unmatched} sent before the "
          f"publisher had matched the recorder")


# ------------------------------------------------------------------ bags written by rosbag2
EXTERNAL = DATA / "external"


def info_lines(bag: Path) -> list[str]:
    r = run("info", str(bag))
    assert r.returncode == 0, r.stderr
    return r.stdout.splitlines()


def test_info_shows_what_the_storage_holds():
    """rosbag2's own bags (test/data/external/README.md): counts from the storage files even
    where metadata.yaml's QoS strings differ from the files' (talker) or its starting_time is
    wrong (wbag, a split bag); an empty bag says it is empty."""
    for name in ("mcap_talker", "sqlite3_talker"):
        lines = info_lines(EXTERNAL / name)
        assert "Messages:          20" in lines, lines
        counts = dict(re.findall(r"Topic: (\S+) \| Type: \S+ \| Count: (\d+)", "\n".join(lines)))
        assert counts == {"/topic": "10", "/rosout": "10", "/parameter_events": "0"}
        assert not [line for line in lines if line.startswith("Warning")], lines
    lines = info_lines(EXTERNAL / "mcap_wbag")
    text = "\n".join(lines)
    assert "Messages:          6074" in lines and "Files:             wbag_0.mcap, wbag_1.mcap, " \
        "wbag_2.mcap, wbag_3.mcap, wbag_4.mcap" in lines
    assert "Start:             " in text and "(0.000001000)" in text     # first stored: 1000 ns
    assert "End:               " in text and "(0.000002998)" in text
    counts = dict(re.findall(r"Topic: (\S+) \| Type: std_msgs/msg/String \| Count: (\d+)", text))
    assert counts == {"AAA": "804", "BBB": "742", "CCC": "742", "DDD": "753", "EEE": "804",
                      "FFF": "772", "GGG": "731", "HHH": "726"}
    assert [line for line in lines if line.startswith("Warning")] == [
        "Warning:           metadata.yaml starting_time 2623 ns, the first stored message is "
        "at 1000 ns"]
    lines = info_lines(EXTERNAL / "sqlite3_empty_bag")
    assert "Messages:          0 (the bag is empty)" in lines
    text = "\n".join(info_lines(EXTERNAL / "mcap_cdr_test"))    # test_msgs is not installed
    assert "Topic: /test_topic | Type: test_msgs/msg/BasicTypes | Count: 3" in text
    assert "Topic: /array_topic | Type: test_msgs/msg/Arrays | Count: 4" in text
    r = run("info", str(EXTERNAL / "mcap_wrong_rmw_test"))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "wrong_format" in r.stderr


def test_info_warns_where_metadata_disagrees(tmp_path):
    bag = tmp_path / "claims_500"
    shutil.copytree(DATA / "section6", bag)
    meta_file = bag / "metadata.yaml"
    meta = yaml.safe_load(meta_file.read_text())
    info = meta["rosbag2_bagfile_information"]
    stored = info["message_count"]
    info["message_count"] = 500
    info["topics_with_message_count"][0]["message_count"] += 403
    meta_file.write_text(yaml.safe_dump(meta))
    lines = info_lines(bag)
    assert f"Messages:          {stored}" in lines, lines
    topic = info["topics_with_message_count"][0]
    name, claimed = topic["topic_metadata"]["name"], topic["message_count"]
    warnings = [line for line in lines if line.startswith("Warning")]
    assert warnings == [
        f"Warning:           metadata.yaml claims 500 messages, the storage holds {stored}",
        f"Warning:           {name}: metadata.yaml claims {claimed} messages, the storage "
        f"holds {claimed - 403}"], warnings


def play_and_count(node, bag: Path, topics: dict[str, type], *args: str,
                   keep=lambda topic, msg: True) -> tuple[subprocess.CompletedProcess, dict]:
    """``boom-bag play BAG ARGS`` while an rclpy subscriber (reliable, keep all) counts what
    arrives on each of ``topics`` ({name: message class}) and passes ``keep``."""
    from rclpy.qos import HistoryPolicy, QoSProfile

    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
    counts = {name: 0 for name in topics}

    def count(name):
        def callback(msg):
            counts[name] += keep(name, msg)
        return callback

    subs = [node.create_subscription(cls, name, count(name), qos) for name, cls in topics.items()]
    try:
        proc = subprocess.Popen([BOOM_BAG, "play", str(bag), "--wait-for-subscribers", "10",
                                 *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True)
        while proc.poll() is None:
            rclpy.spin_once(node, timeout_sec=0.01)
        spin_for(node, 1.0)
        out, err = proc.communicate()
    finally:
        for sub in subs:
            node.destroy_subscription(sub)
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err), counts


def test_play_publishes_every_stored_message_of_rosbag2_bags(node):
    from rcl_interfaces.msg import Log
    from std_msgs.msg import String

    talker = [(t, m) for t, _, _, m in read_messages(EXTERNAL / "mcap_talker")]
    (logger,) = {m.name for t, m in talker if t == "/rosout"}
    for name in ("mcap_talker", "sqlite3_talker"):
        r, counts = play_and_count(
            node, EXTERNAL / name, {"/topic": String, "/rosout": Log},
            "--topics", "/topic", "/rosout", "--rate", "10",
            keep=lambda topic, msg: topic != "/rosout" or msg.name == logger)
        assert r.returncode == 0, r.stderr
        assert counts == {"/topic": 10, "/rosout": 10}, (name, counts)
        assert "published 20 messages" in r.stdout, r.stdout
    wbag = [(t, s) for t, _, s, _ in read_messages(EXTERNAL / "mcap_wbag")]
    assert [s for _, s in wbag] == sorted(s for _, s in wbag)     # one stream, in time order
    expected = {t: [x for x, _ in wbag].count(t) for t in sorted({x for x, _ in wbag})}
    r, counts = play_and_count(node, EXTERNAL / "mcap_wbag", {t: String for t in expected})
    assert r.returncode == 0, r.stderr
    assert counts == expected and sum(counts.values()) == 6074, counts
    r, counts = play_and_count(node, EXTERNAL / "sqlite3_empty_bag", {"/rosout": Log},
                               "--topics", "/rosout")
    assert r.returncode == 0 and "published 0 messages" in r.stdout, r.stdout + r.stderr
    r = run("play", str(EXTERNAL / "mcap_cdr_test"))
    assert r.returncode == 2 and "test_msgs/msg/" in r.stderr and r.stderr.count("\n") == 1


def test_play_that_publishes_nothing_fails(tmp_path):
    r = run("play", str(EXTERNAL / "mcap_talker"), "--topics", "/topic", "--start-offset", "60")
    assert r.returncode == 1, r.stdout + r.stderr
    assert "published none of the 10 stored message(s) of /topic" in r.stderr, r.stderr


def test_replay_refuses_bags_without_planner_topics():
    for name in ("mcap_talker", "mcap_wbag", "sqlite3_empty_bag"):
        r = run("replay", str(EXTERNAL / name))
        assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stdout + r.stderr
        assert "no planner topics in bag" in r.stderr and "Traceback" not in r.stderr


# ------------------------------------------------------- replay compares what was recorded
def test_replay_compares_only_recorded_outputs(tmp_path):
    from boom_planner.bag.session import INPUTS

    no_cylinders = tmp_path / "no_cylinders"
    copy_bag(DATA / "obstacles", no_cylinders,
             topics=INPUTS + ("/boom/joint_trajectory", "/boom/plan_status"))
    r = run("replay", str(no_cylinders), timeout=240)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.splitlines() == [
        "not compared: /boom/cylinder_commands: not recorded in the bag",
        f"{no_cylinders}: replayed 3 goal(s) in " + r.stdout.split(" goal(s) in ")[1].split(
            " s:")[0] + " s: outputs agree with the recording"], r.stdout
    # What the README's `ros2 bag record /boom/goal /joint_states /boom/joint_trajectory` gives
    # (of a session without obstacles: that command does not record them).
    readme = tmp_path / "readme"
    copy_bag(DATA / "section6", readme,
             topics=("/boom/goal", "/joint_states", "/boom/joint_trajectory"))
    r = run("replay", str(readme), "--check-invariants", timeout=240)
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == 3 and "replayed 1 goal(s)" in lines[2], lines
    assert lines[:2] == ["not compared: /boom/cylinder_commands: not recorded in the bag",
                         "not compared: /boom/plan_status: not recorded in the bag"], lines
    assert lines[2].endswith("outputs agree with the recording; invariants hold"), lines
    recorded = run("replay", str(readme), "--recorded")
    assert recorded.returncode == 0, recorded.stdout + recorded.stderr
    assert recorded.stdout == f"{readme}: recorded outputs: invariants hold\n"


def test_replay_compares_a_recorded_trajectory_without_statuses(tmp_path):
    """Without plan statuses the trajectory after a goal is that goal's: a tampered one is
    still found."""
    bag = tmp_path / "tampered"

    def edit(topic, i, msg):
        if topic == "/boom/joint_trajectory" and i == 2:
            msg.points[1].positions[0] += 0.01
            return msg
        return None

    copy_bag(DATA / "obstacles", bag, edit,
             topics=("/boom/goal", "/joint_states", "/boom/obstacles", "/boom/joint_trajectory"))
    r = run("replay", str(bag), timeout=240)
    assert r.returncode == 1, r.stdout + r.stderr
    assert r.stdout.splitlines()[0].startswith("/boom/joint_trajectory[2]: point 1 positions[0]")


REPLAY_RUNS = 10


def test_replay_shuts_down_cleanly_every_time():
    """No thread traceback at exit (InvalidHandle in 6 of 90 runs before), REPLAY_RUNS times."""
    codes, tracebacks = [], []
    for _ in range(REPLAY_RUNS):
        r = run("replay", str(DATA / "obstacles"), timeout=240)
        codes.append(r.returncode)
        if "Traceback" in r.stderr or "Exception" in r.stderr:
            tracebacks.append(r.stderr)
    assert codes == [0] * REPLAY_RUNS and not tracebacks, (codes, tracebacks[:1])
