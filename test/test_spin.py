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

"""``run_node`` (boom_planner/ros/spin.py): a node that refuses to start leaves no DDS entity
behind for the interpreter's exit; a node slow to leave after SIGINT says where it is."""

from __future__ import annotations

import signal
import subprocess
import sys
import weakref

import pytest
import rclpy
from rclpy.node import Node

from boom_planner.ros import spin
from boom_planner.ros.parameters import StartupError

pytestmark = pytest.mark.ros


def test_a_node_refusing_to_start_is_destroyed_before_rclpy_shuts_down(monkeypatch, capsys):
    made: list[weakref.ref] = []
    alive_at_shutdown: list[bool] = []

    class Refusing(Node):
        def __init__(self) -> None:
            super().__init__("refusing_node")
            made.append(weakref.ref(self))
            self.create_timer(1.0, self.tick)       # a bound callback: a reference cycle
            raise StartupError("parameter x: out of range")

        def tick(self) -> None:
            pass

    shutdown = rclpy.try_shutdown

    def watched_shutdown(*args, **kwargs):
        alive_at_shutdown.append(made[0]() is not None)
        return shutdown(*args, **kwargs)

    monkeypatch.setattr(rclpy, "try_shutdown", watched_shutdown)
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        assert spin.run_node("refusing_node", Refusing, []) == 2
    finally:       # run_node installs a node process's signal handling: pytest's back
        for number, handler in handlers.items():
            signal.signal(number, handler)
    assert alive_at_shutdown == [False]
    assert capsys.readouterr().err == \
        "refusing_node: refusing to start: parameter x: out of range\n"


#: A node process spinning ``run_node`` with a report due 1 s after SIGINT; ``{destroy}``: how
#: its node leaves (Python source of a ``destroy_node`` body).
NODE_SCRIPT = """\
import sys, time
from rclpy.node import Node
from boom_planner.ros import spin
spin.SHUTDOWN_REPORT_S = 1.0
class Leaving(Node):
    def __init__(self):
        super().__init__('leaving_node')
        self.create_timer(0.05, lambda: print('spinning', flush=True))
    def destroy_node(self):
        {destroy}
sys.exit(spin.run_node('leaving_node', Leaving, sys.argv))
"""


def interrupted_node(tmp_path, destroy: str) -> tuple[int, str]:
    """Run :data:`NODE_SCRIPT`, SIGINT it once it spins (its handlers set): exit code, stderr."""
    script = tmp_path / "leaving_node.py"
    script.write_text(NODE_SCRIPT.format(destroy=destroy))
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline() == "spinning\n"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    return proc.returncode, err


def test_a_node_slow_to_leave_after_sigint_writes_where_it_is(tmp_path):
    """A node process still alive ``SHUTDOWN_REPORT_S`` after SIGINT writes every thread's stack
    to its stderr, so a hang at shutdown says where it hangs (once seen in the test tier: a
    planner killed 10 s after SIGINT, its log silent); the node still leaves with 0."""
    code, err = interrupted_node(tmp_path, "time.sleep(2.0); super().destroy_node()")
    assert code == 0
    assert "Timeout (0:00:01)!" in err and "in destroy_node" in err, err


def test_a_node_leaving_at_once_after_sigint_writes_nothing(tmp_path):
    """The usual shutdown leaves no stacks in the log (the report is due after it is gone)."""
    assert interrupted_node(tmp_path, "super().destroy_node()") == (0, "")
