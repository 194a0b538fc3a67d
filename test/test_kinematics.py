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

"""Forward kinematics (Eq. 1-3) against the paper, its matrices and finite differences."""

from dataclasses import replace

import numpy as np
import pytest

from boom_planner.config import load_config
from boom_planner.kinematics import (PlanarLevers, centre_of_gravity_radius, joint_points,
                                     outlet, outlet_and_jacobian, outlet_jacobian,
                                     potential_energy)


@pytest.fixture(scope="module")
def boom46():
    return load_config("config/boom_46m.yaml").boom


def test_section6_solution_reaches_the_reported_outlet(boom46):
    """Paper Section 6: [0, 14, 175, 172, 175, 175] deg gives (45.47, 1.46, 0) in its frame."""
    position = outlet(boom46, np.deg2rad([0, 14, 175, 172, 175, 175]))
    np.testing.assert_allclose(position, [45.47, 0.0, 1.46], atol=0.01)


def _paper_matrices(q, lengths, a6_sign):
    """Eq. 1's A0..A6 (paper frame); ``a6_sign`` = -1 is the printed A6, +1 the corrected one."""
    c, s = np.cos(q), np.sin(q)
    l1, l2, l3, l4, l5 = lengths
    a0 = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1.0]])
    a1 = np.array([[c[0], 0, s[0], 0], [s[0], 0, -c[0], 0], [0, 1, 0, 0], [0, 0, 0, 1]])

    def planar(k, length):
        return np.array([[c[k], -s[k], 0, length * c[k]], [s[k], c[k], 0, length * s[k]],
                         [0, 0, 1, 0], [0, 0, 0, 1]])
    chain = [a0, a1, planar(1, l1), planar(2, -l2), planar(3, l3), planar(4, -l4),
             planar(5, a6_sign * l5)]
    t = np.eye(4)
    for a in chain:
        t = t @ a
    return t


def test_eq3_closed_form_matches_eq3_not_the_printed_a6():
    """Eq. 3's p_y with its +l5 term is what the FK computes; the printed A6 (-l5) is a typo."""
    rng = np.random.default_rng(1)
    lengths = [9.0, 9.0, 8.0, 10.0, 10.0]
    for q in rng.uniform(0, np.pi, (20, 6)):
        c = np.cumsum(q[1:])                           # theta_2, theta_2+theta_3, ...
        l1, l2, l3, l4, l5 = lengths
        p_y = (l5 * np.sin(c[4]) - l4 * np.sin(c[3]) + l3 * np.sin(c[2]) - l2 * np.sin(c[1])
               + l1 * np.sin(c[0]))
        p_x = np.cos(q[0]) * (l5 * np.cos(c[4]) - l4 * np.cos(c[3]) + l3 * np.cos(c[2])
                              - l2 * np.cos(c[1]) + l1 * np.cos(c[0]))
        boom = replace(load_config("config/boom_46m.yaml").boom,
                       arm_lengths=np.array(lengths))
        ours = outlet(boom, q)
        assert ours[2] == pytest.approx(p_y, abs=1e-9)   # paper y (up) = ROS z
        assert ours[0] == pytest.approx(p_x, abs=1e-9)


def test_fk_works_for_any_number_of_arms_and_batches(boom46):
    three = replace(boom46, arm_lengths=np.array([10.0, 8.0, 6.0]),
                    arm_masses=np.ones(3), joint_min=np.zeros(4), joint_max=np.full(4, np.pi),
                    joint_names=tuple("abcd"), transport_pose=np.zeros(4))
    q = np.array([[0.0, 0.0, np.pi, np.pi], [np.pi / 2, np.pi / 2, np.pi, np.pi]])
    points = joint_points(three, q)
    assert points.shape == (2, 4, 3)
    np.testing.assert_allclose(points[0, -1], [24.0, 0.0, 0.0], atol=1e-12)   # straight out
    np.testing.assert_allclose(points[1, -1], [0.0, 0.0, 24.0], atol=1e-12)   # straight up


def test_slew_rotates_about_z_and_frame_is_rep103(boom46):
    straight = np.array([np.pi / 2, 0.0, np.pi, np.pi, np.pi, np.pi])
    np.testing.assert_allclose(outlet(boom46, straight), [0.0, 46.0, 0.0], atol=1e-9)


def test_jacobian_matches_finite_differences(boom46):
    q = np.random.default_rng(3).uniform(boom46.joint_min, boom46.joint_max, (10, 6))
    jac = outlet_jacobian(boom46, q)
    eps = 1e-6
    numeric = np.stack([(outlet(boom46, q + eps * e) - outlet(boom46, q - eps * e)) / (2 * eps)
                        for e in np.eye(6)], axis=-1)
    np.testing.assert_allclose(jac, numeric, atol=1e-6)


def test_planar_levers_give_the_damped_least_squares_step_of_the_full_jacobian(boom46):
    # The closed-form step in the boom plane's basis against J_f^T (J_f J_f^T + d^2 I)^-1 e
    # with the 3 x 6 Jacobian, frozen joints' columns zeroed, in boom_base.
    rng = np.random.default_rng(5)
    q = rng.uniform(boom46.joint_min, boom46.joint_max, (40, 6))
    goal = np.array([12.0, -20.0, 18.0])
    free = rng.random((40, 6)) < 0.7
    damping_squared = rng.uniform(1e-6, 2.5e-3, 40)
    tip, jac = outlet_and_jacobian(boom46, q)
    jf = jac * free[:, None, :]
    expected = (jf.transpose(0, 2, 1) @ np.linalg.solve(
        jf @ jf.transpose(0, 2, 1) + damping_squared[:, None, None] * np.eye(3),
        (goal - tip)[..., None]))[..., 0]
    levers = PlanarLevers.of(boom46, q)
    error = levers.goal_error(boom46, goal)
    np.testing.assert_allclose(np.linalg.norm(error, axis=1), np.linalg.norm(goal - tip, axis=1))
    step = levers.damped_step(error, damping_squared, free)
    np.testing.assert_allclose(step, expected, rtol=1e-7, atol=1e-10)
    assert not step[~free].any()
    all_free = (jac.transpose(0, 2, 1) @ np.linalg.solve(
        jac @ jac.transpose(0, 2, 1) + 1e-3 * np.eye(3), (goal - tip)[..., None]))[..., 0]
    np.testing.assert_allclose(levers.damped_step(error, 1e-3), all_free, rtol=1e-7, atol=1e-10)
    # J dq in the same basis: (t, r, z) components of the full Jacobian's product.
    dq = rng.normal(size=(40, 6))
    moved = (jac @ dq[..., None])[..., 0]
    c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
    np.testing.assert_allclose(levers.jacobian_times(dq), np.stack(
        (c * moved[:, 1] - s * moved[:, 0], c * moved[:, 0] + s * moved[:, 1], moved[:, 2]),
        axis=1), atol=1e-9)
    np.testing.assert_allclose(levers.rows(free[:, 0]).lever_r, levers.lever_r[free[:, 0]])


def test_centre_of_gravity_and_potential_energy_of_a_horizontal_boom(boom46):
    straight = np.array([0.0, 0.0, np.pi, np.pi, np.pi, np.pi])
    mids = np.cumsum(boom46.arm_lengths) - boom46.arm_lengths / 2
    expected = mids @ boom46.arm_masses / boom46.arm_masses.sum()
    assert centre_of_gravity_radius(boom46, straight) == pytest.approx(expected)
    assert potential_energy(boom46, straight) == pytest.approx(0.0, abs=1e-6)
    upright = straight.copy()
    upright[1] = np.pi / 2
    assert centre_of_gravity_radius(boom46, upright) == pytest.approx(0.0, abs=1e-9)
    assert potential_energy(boom46, upright) == pytest.approx(9.80665 * expected *
                                                              boom46.arm_masses.sum())
