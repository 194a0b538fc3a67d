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
behind for the interpreter's exit."""

from __future__ import annotations

import signal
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
