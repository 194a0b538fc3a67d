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

"""A node's process: SIGINT/SIGTERM handling, spinning and a clean shutdown (Jazzy ``main()``)."""

from __future__ import annotations

import faulthandler
import gc
import signal
import sys
import threading
from typing import Any, Callable

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from .parameters import StartupError

#: How often (s) the spin loop looks at the stop request between callbacks.
SPIN_PERIOD = 0.1
#: A process still alive this long (s) after the first SIGINT / SIGTERM writes the stack of
#: every thread to stderr (its log): where a shutdown hangs, for whoever kills it.
SHUTDOWN_REPORT_S = 5.0
#: Set by SIGINT / SIGTERM: the spin loop ends, then the node shuts down.
_stop_requested = threading.Event()


def _request_stop(signum: int, frame: Any) -> None:
    """SIGINT / SIGTERM only ask the spin loop to end: no exception is raised into whatever
    the main thread is doing (an rclpy call holding a lock), and a second signal (two Ctrl-C,
    ``timeout -s INT`` and launch both sending) asks again, harmlessly.  The first one also arms
    :data:`SHUTDOWN_REPORT_S` (faulthandler's own thread: it fires even if the interpreter's
    exit hangs; a process that is gone by then reports nothing)."""
    if not _stop_requested.is_set():
        faulthandler.dump_traceback_later(SHUTDOWN_REPORT_S, exit=False)
    _stop_requested.set()


def init_for_spinning(args: list[str] | None) -> None:
    """``rclpy.init`` for a node's main() with this module's signal handling.

    With rclpy's own handlers the context is shut down from the signal, in the middle of
    whatever callback runs; a timer publishing then fails ("publisher's context is invalid").
    Here the spin loop ends between callbacks, then :func:`stop_spinning` lets the context go.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _request_stop)
    signal.signal(signal.SIGTERM, _request_stop)


def stop_spinning(executor: Executor | None, node: Node | None) -> None:
    """Shut the executor down, destroy the node, shut rclpy down.

    Called from the thread that spun, after its loop ended: no callback is running.  rclpy's
    shutdown puts back the signal handlers it found at ``init`` (the default ones): SIGINT
    stays ignored while the process leaves, SIGTERM kills it (what ``ros2 launch`` escalates to).
    """
    if executor is not None:
        executor.shutdown()
    if node is not None:
        node.destroy_node()
    else:
        # A node whose __init__ raised is unreachable but kept by reference cycles (its bound
        # callbacks): collected here its DDS entities go while the context is valid, not at
        # interpreter exit after rclpy's shutdown (once seen to hang the process there).
        gc.collect()
    rclpy.try_shutdown()
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_node(name: str, make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """The Jazzy ``main()`` of every node: init, spin a ``SingleThreadedExecutor`` until
    SIGINT/SIGTERM or an external shutdown, clean shutdown.

    Single-threaded on purpose: every callback of these nodes is short (planning and the sim's
    integration run in threads of their own), and rclpy 7.1's ``MultiThreadedExecutor`` spins
    its wait loop on tasks queued in its pool but not yet started (ros2/rclpy#1452, fixed after
    Jazzy's 7.1 by ros2/rclpy#1547), starving its own workers of the GIL.  Measured on this
    2-core machine while jogging: the planner's 20 Hz jog timer went up to 1.35 s without a
    tick and the node used 64-72 % of a core; single-threaded the longest gap was 57 ms at
    30 %.  A jog stream or joint states late by that much rightly stop the boom (stale input).
    Over the whole ROS test tier 10 node callbacks took longer than 20 ms, the longest a scene
    rebuild of 102 ms: what one callback can delay a stop or a joint state by.

    Exit 0 after SIGINT/SIGTERM or an external shutdown; 2 with one line on stderr when the node
    cannot start (bad parameters: :class:`StartupError`, or rcl refusing the arguments).
    """
    try:
        init_for_spinning(args)
    except Exception as exc:   # noqa: BLE001 - rcl reports an unreadable --params-file here
        print(f"{name}: cannot start: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    node, executor = None, None
    try:
        node = make_node()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not _stop_requested.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_PERIOD)
    except StartupError as exc:
        print(f"{name}: refusing to start: {exc}", file=sys.stderr)
        return 2
    except ExternalShutdownException:
        pass
    finally:
        stop_spinning(executor, node)
    return 0
