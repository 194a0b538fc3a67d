"""Particle swarm optimisation: the standard PSO (Eq. 4) and the improved PSO (Eq. 5-7).

One vectorised implementation; a step updates the whole swarm ``(N, D)`` at once.

Standard PSO, Eq. 4::

    v <- w0 v + c1 r1 (p - x) + c2 r2 (g - x),     x <- x + v

Improved PSO:

* Eq. 5, inertia schedule.  As printed, ``w = w0 (1 + cos(t/Tmax)) / 2`` only lowers ``w`` from
  0.729 to 0.56 over a run (cos 1 = 0.54), which hardly changes the search; the usual form of a
  cosine-annealed inertia is ``w0 (1 + cos(pi t / Tmax)) / 2``, which takes ``w`` from ``w0`` to
  0 (exploration first, exploitation last).  Both are offered (``pso.inertia_schedule``:
  ``half_cosine`` or ``paper``); the benchmark compares them.
* Eq. 6, velocity clamp: ``|v_d| <= (x_d^max - x_d^min) / 2``.
* Eq. 7, distance-dependent coefficients.  As printed the factor is
  ``((1 - |p - x|) / (x^max - x^min))^2``, which mixes radians with a pure number and changes
  with the unit of the angles.  The consistent reading is ``(1 - |p - x| / (x^max - x^min))^2``:
  1 when the particle sits on its memory, falling to 0 when it is a whole range away, so far
  particles are pulled gently and near ones firmly.  Eq. 7 prints the factor in place of ``c1``
  and ``c2``, yet Section 5 sets ``c1 = c2 = 1.49`` for the improved PSO's runs, which would then
  be unused; the factor is read as modulating them: ``c1 k1 r1 (p - x) + c2 k2 r2 (g - x)``.
  (Without ``c1``/``c2`` the pull never exceeds 1 and, with the inertia annealed towards 0,
  the swarm stalls early.)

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
    """Inertia weight at iteration ``t``: constant (Eq. 4) or scheduled (Eq. 5, see module)."""
    if settings.algorithm == "standard":
        return settings.w0
    phase = t / settings.iterations
    if settings.inertia_schedule == "paper":
        return settings.w0 * (1.0 + np.cos(phase)) / 2.0
    return settings.w0 * (1.0 + np.cos(np.pi * phase)) / 2.0


def attraction(memory: np.ndarray, x: np.ndarray, span: np.ndarray) -> np.ndarray:
    """Eq. 7's factor, consistent reading: ``(1 - |memory - x| / span)^2``, dimensionless."""
    return (1.0 - np.abs(memory - x) / span) ** 2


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
        x = np.clip(np.asarray(initial, dtype=float), lower, upper)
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
        w = inertia(settings, t)
        if improved:                                       # Eq. 7
            k1 = attraction(p, x, span)
            k2 = attraction(g, x, span)
            v = w * v + settings.c1 * k1 * r1 * (p - x) + settings.c2 * k2 * r2 * (g - x)
            np.clip(v, -v_max, v_max, out=v)               # Eq. 6
        else:                                              # Eq. 4
            v = w * v + settings.c1 * r1 * (p - x) + settings.c2 * r2 * (g - x)
        x = x + v
        out = (x < lower) | (x > upper)
        x = np.clip(x, lower, upper)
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
