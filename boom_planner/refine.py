"""Local refinement after the swarm: damped least squares on the outlet position error.

The swarm finds the region of a good configuration; it is poor at the last millimetres (the paper
stopped at 0.047 m).  From each candidate, damped least squares (Levenberg-Marquardt on the
3-vector error, the redundant 6-joint boom giving the minimum-norm step)::

    dq = J^T (J J^T + lambda^2 I)^-1 e

moves the outlet onto the goal while changing the joints as little as possible, so the
sub-objectives the swarm chose (energy, tilt, clearances) are kept to first order.  Joints that
reach a limit are frozen (their Jacobian column removed) and the step is recomputed, so the
result stays within the limits.  Vectorised over a batch of candidates.
"""

from __future__ import annotations

import numpy as np

from .config import BoomGeometry
from .kinematics import outlet, outlet_jacobian

#: Damping (m): large enough to keep steps sane near singular (stretched-out) poses.
DAMPING = 0.05
MAX_ITERATIONS = 40


def refine_position(boom: BoomGeometry, q: np.ndarray, goal: np.ndarray,
                    tolerance: float = 1e-4,
                    iterations: int = MAX_ITERATIONS) -> tuple[np.ndarray, np.ndarray]:
    """Refine configurations ``(M, n)`` towards ``goal``; return them and their errors (m)."""
    q = np.array(np.atleast_2d(q), dtype=float)
    goal = np.asarray(goal, dtype=float)
    lower, upper = boom.joint_min, boom.joint_max
    eye = np.eye(3) * DAMPING ** 2
    for _ in range(iterations):
        error = goal - outlet(boom, q)
        norm = np.linalg.norm(error, axis=-1)
        active = norm > tolerance
        if not active.any():
            break
        jac = outlet_jacobian(boom, q[active])
        e = error[active]
        free = np.ones(jac.shape[::2], dtype=bool)          # (M, n)
        step = np.zeros_like(q[active])
        for _pass in range(q.shape[1]):
            jf = jac * free[:, None, :]
            lam = np.linalg.solve(jf @ jf.transpose(0, 2, 1) + eye, e[..., None])[..., 0]
            step = (jf.transpose(0, 2, 1) @ lam[..., None])[..., 0]
            target = q[active] + step
            blocked = free & (((target < lower) & (step < 0)) | ((target > upper) & (step > 0)))
            if not blocked.any():
                break
            free &= ~blocked
        q[active] = np.clip(q[active] + step, lower, upper)
    error = np.linalg.norm(goal - outlet(boom, q), axis=-1)
    return q, error
