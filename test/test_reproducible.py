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

"""The numerics pinning that the shipped bags' bit-for-bit replays rely on (reproducible.py)."""

import os
import subprocess
import sys

from boom_planner import reproducible


def test_pin_sets_what_is_unset_and_keeps_what_is_set(monkeypatch):
    monkeypatch.setattr(reproducible.platform, "machine", lambda: "x86_64")
    environ = {"OPENBLAS_CORETYPE": "Zen"}
    reproducible.pin(environ)
    assert environ == {"OPENBLAS_CORETYPE": "Zen",
                       "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR"}


def test_pin_leaves_other_architectures_alone(monkeypatch):
    monkeypatch.setattr(reproducible.platform, "machine", lambda: "aarch64")
    environ: dict[str, str] = {}
    reproducible.pin(environ)
    assert environ == {}


def test_the_suite_and_the_processes_it_starts_compute_as_an_avx2_cpu():
    # (conftest pins before numpy is imported; a child's numpy then has the AVX-512 dispatch
    # targets off and its OpenBLAS names the Haswell kernels)
    if reproducible.platform.machine().lower() not in ("x86_64", "amd64"):
        return
    for name, value in reproducible.PINNED.items():
        assert os.environ[name] == value
    disabled = reproducible.PINNED["NPY_DISABLE_CPU_FEATURES"].split()
    probe = ("import numpy._core._multiarray_umath as m; "
             f"print(any(m.__cpu_features__.get(f) for f in {disabled!r}))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         env={**os.environ, "OPENBLAS_VERBOSE": "2"}, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
    assert "Core: Haswell" in out.stdout + out.stderr
