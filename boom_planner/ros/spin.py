"""A node's process: SIGINT/SIGTERM handling, spinning and a clean shutdown (Jazzy ``main()``)."""

from __future__ import annotations

import signal
import sys
from typing import Any, Callable

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from .parameters import StartupError


def _interrupt(signum: int, frame: Any) -> None:
    """The first SIGINT/SIGTERM ends the spin; later ones (a second Ctrl-C, ``timeout -s INT``
    and launch both sending) are ignored so that they cannot interrupt the clean shutdown."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    raise KeyboardInterrupt


def init_for_spinning(args: list[str] | None) -> None:
    """``rclpy.init`` for a node's main(): SIGINT and SIGTERM end the spin as KeyboardInterrupt.

    With rclpy's own handlers the context is shut down from the signal while executor threads
    may be inside a callback; a timer publishing then fails ("publisher's context is invalid")
    and rclpy prints the lost task's exception at exit.  Here the main thread leaves the spin
    first, :func:`stop_spinning` lets the running callbacks finish, then the context goes.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)


def stop_spinning(executor: Executor | None, node: Node | None) -> None:
    """Shut the executor down (waiting for running callbacks), destroy the node, shut down.

    rclpy's shutdown puts back the signal handlers it found at ``init`` (the default ones, which
    kill the process): the process is leaving, so SIGINT and SIGTERM stay ignored until it has.
    """
    if executor is not None:
        executor.shutdown()
    if node is not None:
        node.destroy_node()
    rclpy.try_shutdown()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def run_node(name: str, make_node: Callable[[], Node], threads: int,
             args: list[str] | None = None) -> int:
    """The Jazzy ``main()`` of every node: init, spin a ``MultiThreadedExecutor`` (``threads``
    threads, so that callbacks in separate groups run side by side), clean shutdown.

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
        executor = MultiThreadedExecutor(num_threads=threads)
        executor.add_node(node)
        executor.spin()
    except StartupError as exc:
        print(f"{name}: refusing to start: {exc}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        stop_spinning(executor, node)
    return 0
