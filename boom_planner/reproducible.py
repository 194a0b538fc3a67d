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

"""The same floating-point results on every x86-64 CPU: what a bag replayed on another machine
than the one that recorded it needs to compare bit for bit.

numpy picks its vectorised loops (sine, cosine, exponential, ...) by the CPU's features when it
is imported, and its bundled OpenBLAS picks its matrix kernels by the CPU model; the AVX-512
loops and kernels round some last bits differently from the AVX2 ones.  The swarm (Eq. 5-7) and
the searches after it turn such a bit into another goal pose or another via-point, so a plan made
on one CPU need not be, bit for bit, the plan made on another: ``test/data/section6``, recorded on
an earlier machine of this project's kind, replayed on an AMD EPYC without AVX-512 with 298
trajectory points instead of 297 (the earlier machine's CPU is not known; AVX-512 dispatch is
the likely difference).

:func:`pin` sets the two environment variables that make every x86-64 CPU with AVX2 and FMA (all
since 2013) take the AVX2 loops (``NPY_DISABLE_CPU_FEATURES``) and OpenBLAS's Haswell kernels
(``OPENBLAS_CORETYPE``), what such an AMD EPYC takes anyway.  It must run before numpy is
imported in the process; processes started afterwards inherit it.  The test suite
(``test/conftest.py``) and ``test/data/record_sessions.py`` pin, so that the shipped bags replay
equal on either kind of CPU; to compare a replay with a recording made on another machine, set
the same two variables for both.  Other architectures are left alone.  This module imports
nothing that imports numpy.
"""

from __future__ import annotations

import os
import platform
from typing import MutableMapping

#: The environment of a process whose numpy computes as an AVX2 CPU's does.
PINNED = {
    # numpy 2.4's dispatch targets above X86_V3 (AVX2, FMA3): AVX-512 Skylake, Ice Lake,
    # Sapphire Rapids (``numpy._core._multiarray_umath.__cpu_dispatch__``).
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    "OPENBLAS_CORETYPE": "Haswell",
}


def pin(environ: MutableMapping[str, str] = os.environ) -> None:
    """Set :data:`PINNED` in ``environ`` where it is not set already (x86-64 only)."""
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return
    for name, value in PINNED.items():
        environ.setdefault(name, value)
