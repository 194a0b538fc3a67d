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

"""The checks a ROS reviewer runs first (ament_flake8, ament_pep257, ament_copyright), with
flake8 and pydocstyle from PyPI and their configuration in setup.cfg."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def sources() -> list[str]:
    tracked = subprocess.run(["git", "ls-files", "*.py"], cwd=ROOT, capture_output=True,
                             text=True)
    if tracked.returncode == 0 and tracked.stdout.strip():
        return tracked.stdout.split()
    return [str(p.relative_to(ROOT)) for p in ROOT.rglob("*.py")
            if not {".venv", "build", "install", "log"} & set(p.parts)]


def test_flake8_at_99_columns():
    out = subprocess.run([sys.executable, "-m", "flake8", *sources()], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_docstrings_as_configured():
    """pydocstyle on both halves of the sources at once (it uses one core: 3.7 s alone here)."""
    files = sources()
    runs = [subprocess.Popen([sys.executable, "-m", "pydocstyle", *half], cwd=ROOT,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            for half in (files[0::2], files[1::2]) if half]   # (none: it would walk the cwd)
    reports = [run.communicate()[0] for run in runs]
    assert runs and all(run.returncode == 0 for run in runs), "".join(reports)


def test_every_source_file_carries_the_licence_header():
    missing = [f for f in sources()
               if "Licensed under the Apache License, Version 2.0" not in
               (ROOT / f).read_text()[:1500] or "Copyright" not in (ROOT / f).read_text()[:200]]
    assert not missing, missing
    assert "Apache License" in (ROOT / "LICENSE").read_text()[:200]
