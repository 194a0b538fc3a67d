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

"""Particle swarm optimisation: the standard PSO (Eq. 4) and the improved PSO (Eq. 5-7).

One vectorised implementation; a step updates the whole swarm ``(N, D)`` at once.

Standard PSO, Eq. 4::

    v <- w0 v + c1 r1 (p - x) + c2 r2 (g - x),     x <- x + v

Improved PSO, ``v <- w(t) v + a1 r1 (p - x) + a2 r2 (g - x)`` clamped by Eq. 6, where the
printed equations allow several readings (all selectable, :func:`inertia`, :func:`pulls`):

* Eq. 5, ``pso.inertia_schedule``: ``paper``, as printed, ``w = w0 (1 + cos(t/Tmax)) / 2``
  (0.729 down to 0.56, cos 1 = 0.54); ``half_cosine``, ``w0 (1 + cos(pi t/Tmax)) / 2``, the
  usual cosine annealing from ``w0`` to 0.
* Eq. 6, velocity clamp: ``|v_d| <= (x_d^max - x_d^min) / 2``.
* Eq. 7, ``pso.eq7_reading``.  As printed the factor ``((1 - |p - x|) / (x^max - x^min))^2``
  mixes an angle with a pure number, so it changes with the unit; the dimensionless reading is
  ``k = (1 - |p - x| / (x^max - x^min))^2`` (1 on the memory, 0 a whole range away).
  ``times_c``: ``a1 = c1 k(p)``, ``a2 = c2 k(g)`` (Section 5 sets ``c1 = c2 = 1.49`` for the
  improved PSO too); ``instead_of_c``: ``a1 = k(p)``, ``a2 = k(g)``, as Eq. 7 prints it;
  ``literal``: the printed factor with the angles in degrees (Table 1's unit), in place of c.

Default: ``paper`` with ``times_c``, Eq. 5 as printed, chosen by ``bench/fig8.py``: Fig. 8
with this swarm and the product's Eq. 14 fitness, from the paper's uniform initial swarm, 100
paired seeds (``bench/fig8.md``).  No reading reproduces Fig. 8's claim there (improved ahead
at the end with p < 0.05 on Section 5); this one comes closest, the only improved reading not
behind the standard PSO on Section 5 and the least behind among Fig. 7's two boxes.  Share of
seeds on which the reading ends below the standard PSO, one-sided paired Wilcoxon p that it
ends lower (in brackets: higher)::

    Eq. 5, Eq. 7                Section 5              two boxes
    paper, times_c (default)    55 %, 0.59 (0.41)      46 %, 0.98 (0.021)
    paper, instead_of_c         41 %, 0.94 (0.063)     25 %, 1 (4.5e-07)
    half_cosine, instead_of_c   34 %, 1 (1.8e-04)      25 %, 1 (1.6e-08)
    half_cosine, times_c        37 %, 0.99 (0.0099)    33 %, 1 (1.4e-06)
    paper, literal               3 %, 1 (5.1e-26)       3 %, 1 (5.4e-24)

Why not: the final fitness is decided by the second basin of Eq. 13's outlet error (the boom
slewed to +-180 deg, arm 1 flat, arm 2 folded back, 10.5 m short of the goal), where about half
of the runs end for every reading and with any subset of Eq. 14's terms.  The improved PSO, its
pull ``c k <= c`` and its inertia falling, settles sooner (median iterations to within 1 % of
its own final fitness 68 vs 78 on Section 5) and ends in the wrong basin more often (seeds on
which only the standard / only the improved PSO reaches the goal's basin:
13 / 6 on Section 5, 23 / 6 among the boxes, sign test p = 0.0012).  Where both end in the
goal's basin it does converge further, as Fig. 8 says: with Eq. 13 alone on 93 % of those seeds
(p = 6e-11), with Eq. 14 as shipped on 64 % (p = 0.033; boxes 55 %, p = 0.08), while adding
any one of f1 .. f4 alone to Eq. 13 takes that lead away (40-56 %).

Beyond the paper, a run stops early after ``stall_iterations`` iterations whose relative gain of
the best fitness stays below ``stall_tolerance`` (the planner's refinement finishes the job).

Both variants clip positions to the bounds (the joint limits) and stop a velocity component that
runs into a bound.  Randomness comes only from the ``numpy.random.Generator`` passed in, so the
same seed gives the same result bit for bit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .config import PSOSettings


@dataclass
class PSOResult:
    """What a swarm run found (cf. ``scipy.optimize.OptimizeResult``)."""

    x: np.ndarray                    # best position found
    fun: float                       # its fitness
    nit: int                         # iterations run
    nfev: int                        # fitness evaluations (particles x iterations + initial)
    history: np.ndarray              # best fitness after each iteration, (nit + 1,)
    wall_time: float                 # s
    message: str
    personal_best: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    personal_best_fitness: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))


def inertia(settings: PSOSettings, t: int) -> float:
    """Inertia weight at iteration ``t``: constant ``w0`` (Eq. 4) or scheduled (Eq. 5).

    ``paper``: ``w0 (1 + cos(t / Tmax)) / 2``; ``half_cosine``: ``w0 (1 + cos(pi t / Tmax)) / 2``.
    """
    if settings.algorithm == "standard":
        return settings.w0
    phase = t / settings.iterations
    if settings.inertia_schedule == "paper":
        return settings.w0 * (1.0 + np.cos(phase)) / 2.0
    return settings.w0 * (1.0 + np.cos(np.pi * phase)) / 2.0


def attraction(memory: np.ndarray, x: np.ndarray, span: np.ndarray) -> np.ndarray:
    """Eq. 7's factor, dimensionless reading: ``(1 - |memory - x| / span)^2``."""
    return (1.0 - np.abs(memory - x) / span) ** 2


def literal_attraction(memory: np.ndarray, x: np.ndarray, span: np.ndarray) -> np.ndarray:
    """Eq. 7's factor as printed, ``((1 - |memory - x|) / span)^2``, with the angles (radians
    in, as the planner's swarm flies) converted to degrees, Table 1's unit."""
    return ((1.0 - np.rad2deg(np.abs(memory - x))) / np.rad2deg(span)) ** 2


def pulls(settings: PSOSettings, p: np.ndarray, g: np.ndarray, x: np.ndarray,
          span: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients of ``r1 (p - x)`` and ``r2 (g - x)`` in the velocity update.

    Eq. 4: ``c1``, ``c2``.  Eq. 7 (improved PSO), by ``settings.eq7_reading``: ``times_c``
    ``c1 k(p), c2 k(g)``; ``instead_of_c`` ``k(p), k(g)``; ``literal`` the printed factor in
    degrees, in place of ``c1``, ``c2`` (``k`` = :func:`attraction`).
    """
    if settings.algorithm == "standard":
        return np.full_like(x, settings.c1), np.full_like(x, settings.c2)
    if settings.eq7_reading == "literal":
        return literal_attraction(p, x, span), literal_attraction(g, x, span)
    k1, k2 = attraction(p, x, span), attraction(g, x, span)
    if settings.eq7_reading == "instead_of_c":
        return k1, k2
    return settings.c1 * k1, settings.c2 * k2


def minimise(fun: Callable[[np.ndarray], np.ndarray], lower: np.ndarray, upper: np.ndarray,
             settings: PSOSettings, rng: np.random.Generator,
             initial: np.ndarray | None = None,
             cancelled: Callable[[], bool] | None = None) -> PSOResult:
    """Minimise ``fun: (N, D) -> (N,)`` within ``[lower, upper]``.

    ``initial`` (``(N, D)``) sets the starting swarm (the planner warm-starts it around the
    current configuration); otherwise it is drawn uniformly within the bounds.  ``cancelled``
    is polled once per iteration; when it returns True the run stops (message ``cancelled``).
    """
    began = time.perf_counter()
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if lower.shape != upper.shape or lower.ndim != 1:
        raise ValueError(f"lower {lower.shape} and upper {upper.shape} must be equal 1-D shapes")
    n, dim = settings.particles, lower.size
    span = upper - lower
    if initial is None:
        x = lower + rng.random((n, dim)) * span
    else:
        x = np.asarray(initial, dtype=float).clip(lower, upper)
        if x.shape != (n, dim):
            raise ValueError(f"initial swarm has shape {x.shape}, expected {(n, dim)}")
    v_max = span / 2.0                                     # Eq. 6
    v = (rng.random((n, dim)) * 2.0 - 1.0) * 0.1 * span
    fx = _checked(fun(x), n)
    p, fp = x.copy(), fx.copy()
    best = int(np.argmin(fp))
    history = [float(fp[best])]
    stall, nit, message = 0, 0, "reached the iteration limit"
    improved = settings.algorithm == "improved"
    for t in range(settings.iterations):
        if cancelled is not None and cancelled():
            message = "cancelled"
            break
        g = p[best]
        r1 = rng.random((n, dim))
        r2 = rng.random((n, dim))
        a1, a2 = pulls(settings, p, g, x, span)
        v = inertia(settings, t) * v + a1 * r1 * (p - x) + a2 * r2 * (g - x)
        if improved:
            v.clip(-v_max, v_max, out=v)                   # Eq. 6
        x = x + v
        out = (x < lower) | (x > upper)
        x = x.clip(lower, upper)
        v[out] = 0.0
        fx = _checked(fun(x), n)
        better = fx < fp
        p[better] = x[better]
        fp[better] = fx[better]
        previous = history[-1]
        best = int(np.argmin(fp))
        history.append(float(fp[best]))
        nit = t + 1
        gain = previous - history[-1]
        stall = stall + 1 if gain <= settings.stall_tolerance * max(1.0, abs(previous)) else 0
        if settings.stall_iterations and stall >= settings.stall_iterations:
            message = f"no improvement in {stall} iterations"
            break
    return PSOResult(x=p[best].copy(), fun=float(fp[best]), nit=nit, nfev=n * (nit + 1),
                     history=np.asarray(history), wall_time=time.perf_counter() - began,
                     message=message, personal_best=p, personal_best_fitness=fp)


def _checked(values: np.ndarray, n: int) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.shape != (n,):
        raise ValueError(f"the objective returned shape {values.shape}; expected ({n},): it must "
                         "map (N, D) to (N,)")
    return np.where(np.isfinite(values), values, np.inf)
