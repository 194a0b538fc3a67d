"""``boom-bag``: record, play and inspect rosbag2 bags of the boom topics.

    boom-bag record [-o DIR] [--storage mcap|sqlite3] [--topics T ...] [--duration S]
                    [--max-messages N]
    boom-bag play BAG [--rate F] [--topics T ...] [--loop] [--start-offset S]
                  [--qos-from-bag] [--wait-for-subscribers S]
    boom-bag info BAG

Bad input (missing/truncated bag, unknown type, topic not in bag, bad argument) prints one line
``boom-bag: error: ...`` to stderr and exits 2.  Ctrl-C / SIGTERM end recording and playback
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

    from .player import BagPlayer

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
    finally:
        rclpy.try_shutdown()
    print(f"published {player.published} messages from {args.bag}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
