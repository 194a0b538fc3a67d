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

"""Forward kinematics of the slewing, n-arm planar boom (Jin & Wu 2013, Section 2, Eq. 1-3).

Joint vector ``q = [slew, theta_2, theta_3, ..., theta_{n+1}]`` in radians, the paper's Table 1
convention: ``slew`` turns the boom about the vertical axis; ``theta_2`` is the elevation of arm 1
above the horizontal; ``theta_3 .. theta_{n+1}`` are the *interior* angles between consecutive
arms (pi = straight on, 0 = folded back onto the previous arm).  The absolute elevation of arm k
is therefore::

    phi_1 = theta_2,    phi_k = phi_{k-1} + theta_{k+1} - pi

and, with the horizontal reach ``R = sum_k l_k cos(phi_k)``, the outlet in ``boom_base``
(REP-103: x forward at slew 0, z up) is::

    x = R cos(slew),  y = R sin(slew),  z = base_height + sum_k l_k sin(phi_k)

This is Eq. 3 of the paper: there ``-l_2 c23 = l_2 cos(theta_2 + theta_3 - pi)``, ``+l_3 c234 =
l_3 cos(theta_2 + theta_3 + theta_4 - 2 pi)`` and so on, the alternating signs being the interior
angle convention.  The paper's frame has y up and z sideways, so its point (x, y, z) is
(x, -z, y) here; its p_z = -s1(...) puts the boom on -z for a positive slew, which is +y in ROS.

The printed A6 matrix of Eq. 1 carries ``-l_5`` in its translation column.  With the signs of
A2..A5 alternating (+l1, -l2, +l3, -l4) the fifth must be ``+l_5``, and Eq. 3's ``+l_5 c23456``
agrees: A6's sign is a typo and Eq. 3 is what is implemented (``test_kinematics`` checks the
product of the corrected matrices against this closed form).

Everything is vectorised over a swarm: ``q`` of shape ``(N, n_joints)`` (or ``(n_joints,)``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .config import BoomGeometry

GRAVITY = 9.80665  # m/s^2


def arm_elevations(q: np.ndarray) -> np.ndarray:
    """Absolute elevation phi_k of every arm, shape ``(..., n_arms)``: ``theta_2`` and then
    ``theta_{k+1} - pi`` added arm by arm."""
    q = np.asarray(q, dtype=float)
    phi = q[..., 1:] - np.pi
    phi[..., 0] = q[..., 1]
    return phi.cumsum(axis=-1, out=phi)


def planar_points(boom: BoomGeometry, q: np.ndarray) -> np.ndarray:
    """Joint points in the boom plane as (R, z): shape ``(..., n_arms + 1, 2)``.

    Point 0 is the arm-1 pivot, point k the end of arm k, the last one the material outlet.
    """
    phi = arm_elevations(q)
    steps = np.empty(phi.shape + (2,))          # (np.stack cost a tenth of this function)
    np.multiply(boom.arm_lengths, np.cos(phi), out=steps[..., 0])
    np.multiply(boom.arm_lengths, np.sin(phi), out=steps[..., 1])
    points = np.zeros(phi.shape[:-1] + (boom.n_arms + 1, 2))
    steps.cumsum(axis=-2, out=points[..., 1:, :])
    points[..., 1] += boom.base_height
    return points


def to_base_frame(q: np.ndarray, planar: np.ndarray) -> np.ndarray:
    """Rotate planar (R, z) points by the slew angle into ``boom_base``: ``(..., m, 3)``."""
    slew = np.asarray(q, dtype=float)[..., 0, None]
    radius = planar[..., 0]
    points = np.empty(planar.shape[:-1] + (3,))
    np.multiply(radius, np.cos(slew), out=points[..., 0])
    np.multiply(radius, np.sin(slew), out=points[..., 1])
    points[..., 2] = planar[..., 1]
    return points


def joint_points(boom: BoomGeometry, q: np.ndarray) -> np.ndarray:
    """All joint points (pivot, arm ends, outlet) in ``boom_base``: ``(..., n_arms + 1, 3)``."""
    return to_base_frame(q, planar_points(boom, q))


def outlet(boom: BoomGeometry, q: np.ndarray) -> np.ndarray:
    """Material outlet position in ``boom_base`` (Eq. 3 in ROS axes): ``(..., 3)``."""
    return joint_points(boom, q)[..., -1, :]


def outlet_jacobian(boom: BoomGeometry, q: np.ndarray) -> np.ndarray:
    """d(outlet)/dq, shape ``(..., 3, n_joints)``, analytic (see :func:`outlet_and_jacobian`)."""
    return outlet_and_jacobian(boom, q)[1]


def outlet_and_jacobian(boom: BoomGeometry, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The outlet ``(..., 3)`` and d(outlet)/dq ``(..., 3, n_joints)`` from one pass.

    Joint ``theta_{m}`` (m >= 2) turns every arm from arm m-1 on, so its column is the planar
    lever ``(-dz, dR)`` of the outlet about that joint, rotated by the slew; the lever about the
    arm-1 pivot is the outlet itself (Eq. 3), which the refinement needs at every step too.
    """
    q = np.asarray(q, dtype=float)
    levers = PlanarLevers.of(boom, q)
    c, s, lever_r, lever_z = levers.slew_cos, levers.slew_sin, levers.lever_r, levers.lever_z
    radius = lever_r[..., 0]
    tip = np.empty(radius.shape + (3,))
    np.multiply(radius, c, out=tip[..., 0])
    np.multiply(radius, s, out=tip[..., 1])
    np.add(boom.base_height, lever_z[..., 0], out=tip[..., 2])
    jac = np.zeros(q.shape[:-1] + (3, q.shape[-1]))
    jac[..., 0, 0] = -radius * s
    jac[..., 1, 0] = radius * c
    # d R / d theta = -lever_z ; d z / d theta = lever_r
    jac[..., 0, 1:] = -lever_z * c[..., None]
    jac[..., 1, 1:] = -lever_z * s[..., None]
    jac[..., 2, 1:] = lever_r
    return tip, jac


@dataclass(frozen=True)
class PlanarLevers:
    """The outlet and its Jacobian (:func:`outlet_and_jacobian`) in the boom plane's own basis.

    In the basis ``t = (-sin slew, cos slew, 0)``, ``r = (cos slew, sin slew, 0)``, ``z`` the
    Jacobian is block-diagonal: the slew moves the outlet along ``t`` only, by the radius, and
    every other joint moves it within the boom plane by its lever ``(-lever_z, lever_r)``.  So
    the damped least-squares matrix ``J J^T + d^2 I`` is a scalar and a 2 x 2 block, solved in
    closed form on whole batches (:meth:`damped_step`): the same step as a 3 x 3 solve with
    far fewer numpy calls, which is what a refinement's small batches (1-256 rows) pay for.
    """

    #: ``cos`` and ``sin`` of the slew, ``(M,)``.
    slew_cos: np.ndarray
    slew_sin: np.ndarray
    #: The outlet's offset (R, z) from the joint that starts arm k (sums over arms k..n),
    #: ``(M, n_arms)``.
    lever_r: np.ndarray
    lever_z: np.ndarray

    @cached_property
    def products(self) -> np.ndarray:
        """``lever_z ** 2``, ``lever_r ** 2`` and ``lever_z * lever_r`` stacked, ``(M, 3,
        n_arms)``: the 2 x 2 block's terms, one per joint (made when :meth:`damped_step` first
        needs them: :func:`outlet_and_jacobian`, the jog's, does not)."""
        products = np.empty(self.lever_r.shape[:-1] + (3, self.lever_r.shape[-1]))
        np.multiply(self.lever_z, self.lever_z, out=products[..., 0, :])
        np.multiply(self.lever_r, self.lever_r, out=products[..., 1, :])
        np.multiply(self.lever_z, self.lever_r, out=products[..., 2, :])
        return products

    @classmethod
    def of(cls, boom: BoomGeometry, q: np.ndarray) -> PlanarLevers:
        """The levers of configurations ``q`` ``(M, n_joints)`` (Eq. 3's sums, arm k on; any
        leading shape for :func:`outlet_and_jacobian`, whose ``M`` is then that shape; the
        other methods take ``(M, n_joints)``)."""
        phi = arm_elevations(q)
        steps = np.empty((2,) + phi.shape)
        np.multiply(boom.arm_lengths, np.cos(phi), out=steps[0])
        np.multiply(boom.arm_lengths, np.sin(phi), out=steps[1])
        levers = steps[..., ::-1].cumsum(axis=-1)[..., ::-1]
        return cls(np.cos(q[..., 0]), np.sin(q[..., 0]), levers[0], levers[1])

    def rows(self, keep: np.ndarray) -> PlanarLevers:
        """The levers of the rows ``keep`` selects (a boolean mask or indices)."""
        return PlanarLevers(self.slew_cos[keep], self.slew_sin[keep], self.lever_r[keep],
                            self.lever_z[keep])

    def goal_error(self, boom: BoomGeometry, goal: np.ndarray) -> np.ndarray:
        """``goal - outlet`` as (t, r, z) components ``(M, 3)`` (the outlet lies on ``r``)."""
        c, s = self.slew_cos, self.slew_sin
        error = np.empty((len(c), 3))
        error[:, 0] = c * goal[1] - s * goal[0]
        error[:, 1] = c * goal[0] + s * goal[1] - self.lever_r[:, 0]
        np.subtract(goal[2] - boom.base_height, self.lever_z[:, 0], out=error[:, 2])
        return error

    def jacobian_times(self, dq: np.ndarray) -> np.ndarray:
        """``J dq`` in (t, r, z) components for joint changes ``dq`` ``(M, n_joints)``."""
        out = np.empty((len(dq), 3))
        out[:, 0] = self.lever_r[:, 0] * dq[:, 0]
        out[:, 1] = -(self.lever_z * dq[:, 1:]).sum(axis=1)
        out[:, 2] = (self.lever_r * dq[:, 1:]).sum(axis=1)
        return out

    def damped_step(self, vector: np.ndarray, damping_squared: np.ndarray | float,
                    free: np.ndarray | None = None) -> np.ndarray:
        """``J_f^T (J_f J_f^T + d^2 I)^-1 v``: the damped least-squares joint step ``(M, n)``
        for outlet changes ``vector`` in (t, r, z) components (:meth:`goal_error`), with only
        the ``free`` joints' columns (bool ``(M, n)``; all when None)."""
        radius, lr, lz = self.lever_r[:, 0], self.lever_r, self.lever_z
        if free is None:
            slew_lever, wr, wz = radius, lr, lz
            sums = self.products.sum(axis=2)
        else:
            weights = free.astype(float)
            arms = weights[:, 1:]
            slew_lever, wr, wz = radius * weights[:, 0], lr * arms, lz * arms
            sums = np.matmul(self.products, arms[:, :, None])[..., 0]
        a_rr = sums[:, 0] + damping_squared
        a_zz = sums[:, 1] + damping_squared
        a_rz = sums[:, 2]
        det = a_rr * a_zz - a_rz * a_rz
        lam_r = (a_zz * vector[:, 1] + a_rz * vector[:, 2]) / det
        lam_z = (a_rr * vector[:, 2] + a_rz * vector[:, 1]) / det
        step = np.empty((len(vector), lr.shape[1] + 1))
        step[:, 0] = slew_lever * vector[:, 0] / (slew_lever * radius + damping_squared)
        np.subtract(wr * lam_z[:, None], wz * lam_r[:, None], out=step[:, 1:])
        return step


def centre_of_gravity_radius(boom: BoomGeometry, q: np.ndarray,
                             planar: np.ndarray | None = None) -> np.ndarray:
    """Horizontal distance of the boom's centre of gravity from the slewing axis (m).

    The physical quantity behind f3 (Eq. 11): each arm's mass sits at its midpoint.  Shape
    ``(...,)``.  ``planar``: :func:`planar_points` of ``q`` when the caller has them already.
    """
    points = planar_points(boom, q) if planar is None else planar
    mid_r = 0.5 * (points[..., 1:, 0] + points[..., :-1, 0])
    total = boom.arm_masses.sum()
    if total <= 0.0:
        return np.abs(mid_r.mean(axis=-1))
    return np.abs(mid_r @ boom.arm_masses) / total


def potential_energy(boom: BoomGeometry, q: np.ndarray) -> np.ndarray:
    """Gravitational potential energy of the arms relative to the pivot height (J)."""
    points = planar_points(boom, q)
    mid_z = 0.5 * (points[..., 1:, 1] + points[..., :-1, 1]) - boom.base_height
    return GRAVITY * (mid_z @ boom.arm_masses)


def in_limits(boom: BoomGeometry, q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """True where every joint lies within its limits (``(...,)`` bool)."""
    q = np.asarray(q, dtype=float)
    return np.all((q >= boom.joint_min - tol) & (q <= boom.joint_max + tol), axis=-1)
