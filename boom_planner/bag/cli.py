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

"""``boom-bag``: record, play and inspect rosbag2 bags of the boom topics.

    boom-bag record [-o DIR] [--storage mcap|sqlite3] [--compression none|zstd]
                    [--topics T ...] [--duration S] [--max-messages N]
    boom-bag play BAG [--rate F] [--topics T ...] [--loop] [--start-offset S]
                  [--qos-from-bag] [--wait-for-subscribers S]
    boom-bag info BAG
    boom-bag replay BAG [--params-file F] [--seed N] [--running [--namespace NS]]
                    [--check-invariants] [--recorded] [--value-tolerance X]
                    [--time-tolerance S] [--start-tolerance RAD] [--stamp-tolerance S]
                    [--goal-tolerance M] [--plan-timeout S]

``replay`` (see :mod:`.replay`) feeds the bag's planner inputs to a planner_node it starts (or
to a ``--running`` one) and compares the outputs with the recorded ones (those the bag recorded;
a line ``not compared: TOPIC: why`` names each of the others); ``--check-invariants``
also checks every replayed trajectory (limits, collisions, final outlet), ``--recorded`` checks
the recorded trajectories instead, with no planner.  A session with re-targets while moving or a
jog is replayed on the bag's timeline, the planner on simulated time (:mod:`.timeline`).  Each
difference or broken invariant is one line on stdout, then a summary; exit 0 when all agree, 1
when something differs or the planner stopped answering.

Bad input (missing/truncated bag, unknown type, topic not in bag, bad argument) prints one line
``boom-bag: error: ...`` to stderr and exits 2; ``play`` that published nothing from a bag that
holds messages on the played topics exits 1.  Ctrl-C / SIGTERM end recording and playback
cleanly (exit 0); the bag is closed and readable.
"""

from __future__ import annotations

import argparse
import signal
import sys
from typing import Sequence

from .errors import BagError

PROG = "boom-bag"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2 (argparse prints usage too)
        self.exit(2, f"{PROG}: error: {' '.join(message.split())}\n")


def _positive_float(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _nonneg_float(text: str) -> float:
    value = float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def _positive_int(text: str) -> int:
    value = int(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


_positive_float.__name__ = "positive number"  # argparse names the type in its error
_nonneg_float.__name__ = "non-negative number"
_positive_int.__name__ = "positive integer"


def _topic(text: str) -> str:
    if not text.startswith("/"):
        text = "/" + text
    return text


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="Record, play and inspect boom topic bags.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    rec = sub.add_parser("record", help="record boom topics into a new bag")
    rec.add_argument("-o", "--output", help="bag directory to create (default rosbag2_<time>)")
    rec.add_argument("-s", "--storage", choices=("mcap", "sqlite3"), default="mcap")
    rec.add_argument("--compression", choices=("none", "zstd"), default="none",
                     help="zstd: compress the MCAP chunks (mcap storage only)")
    rec.add_argument("--topics", nargs="+", type=_topic, metavar="T",
                     help="topics to record (default: all boom topics)")
    rec.add_argument("--duration", type=_positive_float, metavar="S", help="stop after S seconds")
    rec.add_argument("--max-messages", type=_positive_int, metavar="N",
                     help="stop after N messages")

    play = sub.add_parser("play", help="publish a bag's messages with their recorded timing")
    play.add_argument("bag")
    play.add_argument("-r", "--rate", type=_positive_float, default=1.0, metavar="F")
    play.add_argument("--topics", nargs="+", type=_topic, metavar="T")
    play.add_argument("-l", "--loop", action="store_true")
    play.add_argument("--start-offset", type=_nonneg_float, default=0.0, metavar="S",
                      help="skip the first S seconds of the bag")
    play.add_argument("--qos-from-bag", action="store_true",
                      help="publish every topic with the QoS recorded in the bag "
                           "(default: the boom topic table's QoS for boom topics)")
    play.add_argument("--wait-for-subscribers", type=_nonneg_float, default=0.0, metavar="S",
                      help="wait up to S seconds for a subscriber on every topic")

    info = sub.add_parser("info", help="print what a bag holds")
    info.add_argument("bag")

    rep = sub.add_parser("replay", help="replay a bag into planner_node and compare its outputs")
    rep.add_argument("bag")
    rep.add_argument("--params-file", metavar="F",
                     help="planner parameter file (default BAG/params.yaml, else the shipped one)")
    rep.add_argument("--seed", type=int, metavar="N", help="planner seed (default the file's)")
    rep.add_argument("--running", action="store_true",
                     help="use the planner_node already running instead of starting one")
    rep.add_argument("--namespace", metavar="NS", help="namespace of the --running planner")
    rep.add_argument("--check-invariants", action="store_true",
                     help="also check limits, collisions and final outlet of every trajectory")
    rep.add_argument("--recorded", action="store_true",
                     help="check the invariants of the recorded outputs; start no planner")
    rep.add_argument("--value-tolerance", type=_nonneg_float, default=1e-9, metavar="X",
                     help="trajectory numbers, relative above 1 (default 1e-9)")
    rep.add_argument("--time-tolerance", type=_nonneg_float, default=1e-6, metavar="S",
                     help="time_from_start (s, default 1e-6)")
    rep.add_argument("--start-tolerance", type=_nonneg_float, default=1e-3, metavar="RAD",
                     help="recorded joint state vs recorded plan start (rad, default 1e-3)")
    rep.add_argument("--stamp-tolerance", type=_nonneg_float, default=1e-6, metavar="S",
                     help="handover and jog-tick stamps of a re-target or jog session "
                          "(s, default 1e-6)")
    rep.add_argument("--goal-tolerance", type=_positive_float, default=0.01, metavar="M",
                     help="final outlet vs goal for --check-invariants (m, default 0.01)")
    rep.add_argument("--plan-timeout", type=_positive_float, default=120.0, metavar="S",
                     help="wait per goal for its plan status (s, default 120)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "info":
            from .info import bag_info, format_info

            print(format_info(bag_info(args.bag)))
            return 0
        if args.command == "record":
            return _record(args)
        if args.command == "replay":
            return _replay(args)
        return _play(args)
    except BagError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2


def _init_ros(stop) -> None:
    """``rclpy.init`` with SIGINT/SIGTERM handled here, in the main thread.

    rclpy's own handlers shut the context down from another thread, which races with the
    recorder's rcl calls (seen here: an RCLError traceback from a graph query, and a SIGSEGV on
    exit).  Our handlers only ask the recorder/player to stop; it then leaves its loop, and the
    ``finally`` closes the bag and shuts rclpy down.
    """
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop())


def _record(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from .recorder import BagRecorder, default_bag_name

    recorder = BagRecorder(
        args.output or default_bag_name(),
        storage=args.storage,
        compression=args.compression,
        topics=args.topics,
        max_messages=args.max_messages,
    )  # validates before touching ROS
    _init_ros(recorder.request_stop)
    try:
        recorder.start()
        print(f"recording to {recorder.output} ({args.storage}); Ctrl-C to stop", flush=True)
        recorder.spin(duration=args.duration)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        recorder.stop()
        rclpy.try_shutdown()
    print(f"wrote {recorder.message_count} messages to {recorder.output}", flush=True)
    return 0


def _play(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from .player import BagPlayer, NothingPlayed

    player = BagPlayer(
        args.bag,
        topics=args.topics,
        rate=args.rate,
        loop=args.loop,
        start_offset=args.start_offset,
        qos_from_bag=args.qos_from_bag,
        wait_for_subscribers=args.wait_for_subscribers,
    )  # validates the bag before touching ROS
    _init_ros(player.request_stop)
    try:
        player.play()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except NothingPlayed as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 1
    finally:
        rclpy.try_shutdown()
    topics = ", ".join(f"{t} {n}" for t, n in player.per_topic.items())
    empty = "; the bag holds none" if not player.stored else ""
    print(f"published {player.published} messages from {args.bag} ({topics}){empty}",
          flush=True)
    return 0


def _interrupt(*_: object) -> None:
    raise KeyboardInterrupt


def _replay(args: argparse.Namespace) -> int:
    from .compare import Tolerances
    from .replay import ReplayError, check_recorded, replay_bag

    if args.running and args.seed is not None:
        raise BagError(args.bag, "--seed needs a planner started by the replay (not --running)")
    if args.namespace is not None and not args.running:
        raise BagError(args.bag, "--namespace is for a --running planner")
    if args.recorded:
        violations = check_recorded(args.bag, params_file=args.params_file,
                                    goal_tolerance=args.goal_tolerance)
        for violation in violations:
            print(f"invariant: {violation}")
        verdict = f"{len(violations)} broken invariant(s)" if violations else "invariants hold"
        print(f"{args.bag}: recorded outputs: {verdict}")
        return 1 if violations else 0
    signal.signal(signal.SIGTERM, _interrupt)   # as Ctrl-C: the finally blocks stop the planner
    try:
        result = replay_bag(
            args.bag, params_file=args.params_file, seed=args.seed, start_planner=not args.running,
            namespace=args.namespace, check=args.check_invariants,
            tolerances=Tolerances(args.value_tolerance, args.time_tolerance, args.start_tolerance,
                                  args.stamp_tolerance),
            goal_tolerance=args.goal_tolerance, plan_timeout=args.plan_timeout)
    except ReplayError as exc:
        print(f"{PROG}: replay failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: replay interrupted", file=sys.stderr)
        return 1
    for line in result.findings + result.notes:
        print(line)
    parts = []
    if result.compared:
        parts.append(f"{len(result.differences)} difference(s) from the recording"
                     if result.differences else "outputs agree with the recording")
    if result.checked:
        parts.append(f"{len(result.violations)} broken invariant(s)" if result.violations
                     else "invariants hold")
    print(f"{args.bag}: replayed {result.goals} goal(s) in {result.seconds:.1f} s: "
          f"{'; '.join(parts)}")
    return 0 if result.ok else 1


if __name__ == "__main__":
    sys.exit(main())
