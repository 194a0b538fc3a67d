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

"""Starting and stopping the installed nodes as child processes (``boom-demo``, ``boom-bag
replay``)."""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
from pathlib import Path


def node_command(name: str, params_file: Path, *extra: str) -> list[str]:
    """The installed console script (as a user runs it), or ``python -m`` without one."""
    exe = shutil.which(name)
    head = [exe] if exe else [sys.executable, "-m", f"boom_planner.nodes.{name}"]
    return head + ["--ros-args", "--params-file", str(params_file), *extra]


def stop_process(process: subprocess.Popen, grace: float = 5.0) -> int:
    """SIGINT, wait ``grace`` s, then SIGKILL; the exit code."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    return process.returncode
