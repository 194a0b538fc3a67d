"""Starting and stopping the installed nodes as child processes (``boom-demo``, ``boom-bag replay``)."""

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
