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

"""Where lattices are kept: in memory for the process, and on disk for the next process.

Building the arm-joint lattice of a five-arm boom (:func:`.build_lattice`) and its distances to
the hub takes 2-4 s; a fresh ``boom-plan`` or ``planner_node`` would pay that on its first plan
out of a wound-in pose (or in its warm-up).  A :class:`LatticeStore` with a ``directory`` keeps
each lattice it builds in a file named by a hash of everything the lattice depends on
(:func:`.lattice_key`: boom geometry and limits, the crossing rule, the ground, the lattice
budget) and loads it from there next time (a few milliseconds).  The file holds the key itself
too, so a file whose key does not match, or that cannot be read, is rebuilt (with a log line).
Files are written atomically (a temporary file in the same directory, then renamed), so a
process reading while another writes sees the old file or the new one, never half of one.

The directory is ``$BOOM_PLANNER_CACHE_DIR`` if set (empty: no disk cache), else
``$XDG_CACHE_HOME/boom_planner``, else ``~/.cache/boom_planner``.
"""

from __future__ import annotations

import hashlib
import logging
import os
import tempfile
import threading
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np

from .budget import LatticeBudget
from .config import BoomGeometry, CollisionSettings
from .lattice import (PlanarLattice, build_lattice, ground_floor, lattice_axes,
                      lattice_key)
from .scene import Scene

LOG = logging.getLogger(__name__)
#: Environment variable naming the cache directory (empty: no disk cache).
CACHE_DIR_VARIABLE = "BOOM_PLANNER_CACHE_DIR"


def default_cache_dir() -> Path | None:
    """The lattice cache directory of this user (see the module docstring)."""
    chosen = os.environ.get(CACHE_DIR_VARIABLE)
    if chosen is not None:
        return Path(chosen) if chosen else None
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "boom_planner"


class LatticeStore:
    """Lattices built on first use and kept for later planners of the same boom and ground.

    ``directory``: where lattices are also kept between processes (None: memory only, what a
    test that wants a hermetic store uses).  One store with the default directory is shared by
    the planners of a process (:func:`shared_store`).
    """

    def __init__(self, directory: Path | None = None) -> None:
        self.directory = None if directory is None else Path(directory)
        self._lattices: dict[tuple, PlanarLattice] = {}
        self._lock = threading.Lock()

    def get(self, boom: BoomGeometry, settings: CollisionSettings, scene: Scene,
            budget: LatticeBudget = LatticeBudget(),
            cancelled: Callable[[], bool] | None = None) -> PlanarLattice | None:
        """The lattice of ``boom`` above ``scene``'s ground: kept, loaded from disk, or built
        now (and saved); None when ``cancelled()`` stopped the build (nothing is kept then)."""
        floor = ground_floor(scene)
        key = lattice_key(boom, settings, floor, budget)
        memory_key = (key, budget)
        lattice = self._lattices.get(memory_key)
        if lattice is not None:
            return lattice
        lattice = self._load(key, boom, budget)
        if lattice is None:
            lattice = build_lattice(boom, settings, floor, budget, cancelled)
            if lattice is None:
                return None
            lattice.distances_to(lattice.hub)
            self._save(key, lattice)
        with self._lock:
            return self._lattices.setdefault(memory_key, lattice)

    def forget_maps(self) -> None:
        """:meth:`.PlanarLattice.forget_maps` of every lattice kept in memory."""
        with self._lock:
            lattices = list(self._lattices.values())
        for lattice in lattices:
            lattice.forget_maps()

    def path(self, key: tuple) -> Path | None:
        """The file a lattice of ``key`` is kept in (None without a directory)."""
        if self.directory is None:
            return None
        digest = hashlib.sha256(repr(key).encode()).hexdigest()[:24]
        return self.directory / f"lattice-{digest}.npz"

    def _load(self, key: tuple, boom: BoomGeometry,
              budget: LatticeBudget) -> PlanarLattice | None:
        path = self.path(key)
        if path is None or not path.exists():
            return None
        axes = lattice_axes(boom, budget)
        size = int(np.prod([len(a) for a in axes]))
        try:
            with np.load(path, allow_pickle=False) as data:
                stored_key = str(data["key"])
                free = np.unpackbits(data["free"], count=size).astype(bool)
                hub = int(data["hub"])
                hub_distances = data["hub_distances"].astype(np.int32)
        except (OSError, ValueError, KeyError, zipfile.BadZipFile) as exc:
            LOG.warning("lattice cache %s unreadable (%s); rebuilding it", path, exc)
            return None
        if stored_key != repr(key) or hub_distances.shape != (size,):
            LOG.warning("lattice cache %s was built for another boom or ground; rebuilding it",
                        path)
            return None
        lattice = PlanarLattice(axes, free, budget, distances={hub: hub_distances})
        if lattice.hub != hub:
            LOG.warning("lattice cache %s has another hub; rebuilding it", path)
            return None
        return lattice

    def _save(self, key: tuple, lattice: PlanarLattice) -> None:
        path = self.path(key)
        if path is None:
            return
        distances = lattice.distances_to(lattice.hub)
        compact = distances.astype(np.int16) if distances.max() < 2 ** 15 else distances
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=path.parent, prefix=path.stem, suffix=".tmp",
                                             delete=False) as handle:
                np.savez(handle, key=np.array(repr(key)), free=np.packbits(lattice.free),
                         hub=np.array(lattice.hub), hub_distances=compact)
            os.replace(handle.name, path)
        except OSError as exc:
            LOG.warning("lattice cache %s not written (%s); the next process builds it again",
                        path, exc)
            try:
                os.unlink(handle.name)
            except (OSError, UnboundLocalError):
                pass


_SHARED: LatticeStore | None = None
_SHARED_LOCK = threading.Lock()


def shared_store() -> LatticeStore:
    """The store the planners of this process share unless given their own (disk cache in
    :func:`default_cache_dir`)."""
    global _SHARED
    with _SHARED_LOCK:
        if _SHARED is None:
            _SHARED = LatticeStore(default_cache_dir())
        return _SHARED
