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

"""Hydraulics model: cylinder geometry, flows, valve currents, flow-limited timing, oil volume."""

from pathlib import Path

import numpy as np
import pytest

from boom_planner import config
from boom_planner.config import ConfigError, config_from_params, load_config, read_parameter_file
from boom_planner.hydraulics import HydraulicsModel

CONFIG_DIR = Path(__file__).resolve().parent.parent / "config"
SHIPPED = ("boom_46m.yaml", "paper_sim.yaml")
SECTION6_GOAL_DEG = [0.0, 14.0, 175.0, 172.0, 175.0, 175.0]


@pytest.fixture(scope="module", params=SHIPPED)
def cfg(request):
    return load_config(CONFIG_DIR / request.param)


@pytest.fixture(scope="module")
def cfg46():
    return load_config(CONFIG_DIR / "boom_46m.yaml")


def _grid(model: HydraulicsModel, count: int = 4001) -> np.ndarray:
    share = np.linspace(0, 1, count)[:, None]
    return model.theta_min + (model.theta_max - model.theta_min) * share


def _params(**changes):
    params = read_parameter_file(CONFIG_DIR / "boom_46m.yaml")
    params.update(changes)
    return params


def test_schema_has_the_hydraulics_group():
    names = {p.name for p in config.schema()}
    assert {"hydraulics.bore_m", "hydraulics.pump_flow_l_min",
            "hydraulics.four_bar_joints"} <= names


def test_round_trip_theta_length_theta_over_every_joint_range(cfg):
    model = cfg.hydraulics
    theta = _grid(model)
    back = model.joint_angles_from_lengths(model.cylinder_lengths(theta))
    assert np.max(np.abs(back - theta)) < 1e-9


def test_both_mount_types_are_shipped(cfg):
    assert set(cfg.hydraulics.mount_type) == {"triangle", "four_bar"}


def test_length_derivative_matches_central_difference(cfg):
    model = cfg.hydraulics
    theta = _grid(model, 301)[1:-1]
    h = 1e-6
    numeric = (model.cylinder_lengths(theta + h) - model.cylinder_lengths(theta - h)) / (2 * h)
    assert np.allclose(model.length_derivative(theta), numeric, rtol=1e-6, atol=1e-8)


def test_lengths_stay_within_the_cylinder_and_are_monotone(cfg):
    model = cfg.hydraulics
    length = model.cylinder_lengths(_grid(model))
    assert np.all(length >= model.min_length) and np.all(length <= model.max_length)
    steps = np.diff(length, axis=0)
    assert np.all((steps > 0).all(axis=0) | (steps < 0).all(axis=0))
    # Realistic cylinders: extended length at most twice the retracted one.
    assert np.all(model.max_length <= 2.0 * model.min_length)


def test_lengths_beyond_the_range_clamp_to_the_end_stops(cfg46):
    model = cfg46.hydraulics
    below = model.joint_angles_from_lengths(np.full(5, 0.1))
    above = model.joint_angles_from_lengths(np.full(5, 10.0))
    at_short = np.where(model.extends_with_angle, model.theta_min, model.theta_max)
    at_long = np.where(model.extends_with_angle, model.theta_max, model.theta_min)
    assert np.allclose(below, at_short) and np.allclose(above, at_long)


def test_full_stroke_volume_is_area_times_stroke(cfg):
    model = cfg.hydraulics
    for i in range(model.n_cylinders):
        short = cfg.boom.transport_pose.copy()
        long = short.copy()
        short[i + 1] = model.theta_min[i] if model.extends_with_angle[i] else model.theta_max[i]
        long[i + 1] = model.theta_max[i] if model.extends_with_angle[i] else model.theta_min[i]
        stroke = model.joint_length_max[i] - model.joint_length_min[i]
        extend = model.oil_volume_between(short, long[None])[0]
        retract = model.oil_volume_between(long, short[None])[0]
        piston = np.pi / 4 * model.bore[i] ** 2
        annulus = np.pi / 4 * (model.bore[i] ** 2 - model.rod[i] ** 2)
        assert extend == pytest.approx(piston * stroke * 1000.0, rel=1e-12)
        assert retract == pytest.approx(annulus * stroke * 1000.0, rel=1e-12)
        assert extend > retract
        work = model.hydraulic_work(short, long[None])[0]
        assert work == pytest.approx(model.nominal_pressure * piston * stroke, rel=1e-12)


def _section6_path(cfg, samples: int = 2001):
    start = cfg.boom.transport_pose
    goal = np.deg2rad(SECTION6_GOAL_DEG)
    s = np.linspace(0.0, 1.0, samples)
    q = start + s[:, None] * (goal - start)
    dq_ds = np.broadcast_to(goal - start, q.shape)
    return s, q, dq_ds


def test_flows_stay_within_pump_and_cylinders_at_the_max_path_rate(cfg):
    model = cfg.hydraulics
    s, q, dq_ds = _section6_path(cfg)
    rate = model.max_path_rate(q, dq_ds)
    assert 0.0 < rate < np.inf
    traj = model.cylinder_trajectory(s / rate, q, dq_ds * rate)
    tol = 1e-9
    total = np.abs(traj.flow).sum(axis=1)
    assert np.all(total <= model.pump_flow * (1 + tol))
    limit = np.where(traj.rod_speed > 0, model.max_extend_speed, model.max_retract_speed)
    assert np.all(np.abs(traj.rod_speed) <= limit * (1 + tol))
    assert np.all(np.abs(traj.flow) <= model.valve_max_flow * (1 + tol))
    assert np.all(np.abs(traj.valve_current) <= model.valve_max_current)
    assert np.all(np.abs(dq_ds[:, 0] * rate) <= model.slew_max_rate * (1 + tol))
    # The rate is the largest one: some limit is reached at some sample.
    active = max(total.max() / model.pump_flow, np.max(np.abs(traj.rod_speed) / limit))
    assert active == pytest.approx(1.0, rel=1e-9)
    # Oil: per cylinder |L(goal) - L(start)| x area of the direction moved.
    direct = model.oil_volume_between(q[0], q[-1][None])[0]
    assert traj.total_oil_volume_l == pytest.approx(direct, rel=1e-9)
    assert traj.stroke.min() >= 0.0
    assert np.allclose(traj.stroke, traj.length - model.min_length)


def test_single_joint_path_rate_matches_the_joint_velocity_limit(cfg46):
    model = cfg46.hydraulics
    q = np.deg2rad([0.0, 30.0, 90.0, 90.0, 100.0, 120.0])
    limits = model.joint_velocity_limits(q)
    assert limits.shape == (6,) and np.all(limits > 0)
    for j in range(6):
        e = np.zeros((1, 6))
        e[0, j] = 1.0
        both = min(model.max_path_rate(q[None], e), model.max_path_rate(q[None], -e))
        assert both == pytest.approx(limits[j], rel=1e-12)
    acc = model.joint_acceleration_limits(np.stack((q, q)))
    assert acc.shape == (2, 6) and np.all(acc > 0)


def test_segment_limits_of_a_batch_are_each_paths_own(cfg):
    # The timing asks all segments of a motion at once; each must get what it alone would.
    model, boom = cfg.hydraulics, cfg.boom
    rng = np.random.default_rng(8)
    ends = boom.joint_min + rng.random((7, 2, 6)) * (boom.joint_max - boom.joint_min)
    ends[3, 1, 1:] = ends[3, 0, 1:]                 # only the slew moves
    ends[5, 1] = ends[5, 0]                         # nothing moves
    s = np.linspace(0.0, 1.0, 17)[None, :, None]
    change = (ends[:, 1] - ends[:, 0])[:, None, :]
    q = ends[:, 0, None, :] + s * change
    dq_ds = np.broadcast_to(change, q.shape)
    rates, accel = model.segment_limits(q, dq_ds)
    assert rates.shape == (7,) and accel.shape == q.shape
    for k in range(7):
        assert rates[k] == model.max_path_rate(q[k], dq_ds[k])
        np.testing.assert_array_equal(accel[k], model.joint_acceleration_limits(q[k]))
    assert rates[5] == np.inf and rates[3] == model.slew_max_rate / abs(change[3, 0, 0])


def test_pump_flow_is_shared_when_several_cylinders_move(cfg46):
    model = cfg46.hydraulics
    q = np.deg2rad([[0.0, 30.0, 90.0, 90.0, 100.0, 120.0]])
    alone = model.max_path_rate(q, np.array([[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]]))
    together = model.max_path_rate(q, np.array([[0.0, 0.0, 1.0, 1.0, 0.0, 0.0]]))
    assert together < alone


def test_valve_deadband_saturation_and_sign(cfg46):
    model = cfg46.hydraulics
    db, top = model.valve_deadband, model.valve_max_current
    for i in range(model.n_cylinders):
        current = np.zeros(5)
        for value in (0.0, 0.5 * db, db, -db):
            current[i] = value
            assert model.valve_current_to_flow(current)[i] == 0.0
        current[i] = top
        assert model.valve_current_to_flow(current)[i] == pytest.approx(model.valve_max_flow[i])
        current[i] = 2 * top
        assert model.valve_current_to_flow(current)[i] == pytest.approx(model.valve_max_flow[i])
        current[i] = -(db + top) / 2
        flow = model.valve_current_to_flow(current)[i]
        assert flow == pytest.approx(-model.valve_max_flow[i] / 2)
        assert model.flow_to_valve_current(np.eye(5)[i] * flow)[i] == pytest.approx(current[i])
        assert model.flow_to_rod_speed(np.eye(5)[i] * flow)[i] < 0
    flows = np.array([0.0, 1e-3, -5.0, 1e6, -1e6])
    current = model.flow_to_valve_current(flows)
    assert current[0] == 0.0
    assert db < current[1] < db + 1.0
    assert current[2] < -db
    assert current[3] == top and current[4] == -top


def test_valve_flows_beyond_the_pump_are_scaled_down(cfg46):
    model = cfg46.hydraulics
    flow = model.valve_current_to_flow(np.full(5, model.valve_max_current))
    assert np.abs(flow).sum() == pytest.approx(model.pump_flow)
    assert np.allclose(flow / model.valve_max_flow, flow[0] / model.valve_max_flow[0])


def test_rod_speed_uses_piston_area_out_and_annulus_area_in(cfg46):
    model = cfg46.hydraulics
    speed_out = model.flow_to_rod_speed(np.full(5, 60.0))
    speed_in = model.flow_to_rod_speed(np.full(5, 60.0), direction=-np.ones(5))
    assert np.allclose(speed_out, 0.001 / model.piston_area)
    assert np.allclose(speed_in, -0.001 / model.annulus_area)
    assert np.allclose(model.rod_speed_to_flow(speed_in), -60.0)


def test_short_cylinder_is_refused_naming_the_key_and_joint():
    params = _params()
    max_length = list(params["hydraulics.max_length_m"])
    max_length[4] = 3.5                 # arm 5 needs 3.974 m at 0 deg
    with pytest.raises(ConfigError) as err:
        config_from_params({**params, "hydraulics.max_length_m": max_length})
    assert err.value.key == "hydraulics.max_length_m[4]"
    assert "arm_5_joint" in err.value.reason


def test_linkage_that_cannot_assemble_is_refused():
    params = _params()
    link = list(params["hydraulics.link_length_m"])
    link[3] = 0.3
    with pytest.raises(ConfigError) as err:
        config_from_params({**params, "hydraulics.link_length_m": link})
    assert err.value.key == "hydraulics.link_length_m[3]"
    assert "arm_4_joint" in err.value.reason and "assembled" in err.value.reason


def test_triangle_mount_cannot_drive_a_180_degree_joint():
    params = _params(**{"hydraulics.four_bar_joints": ["arm_3_joint", "arm_4_joint",
                                                       "arm_5_joint"]})
    with pytest.raises(ConfigError) as err:
        config_from_params(params)
    assert err.value.key.endswith("[1]") and "arm_2_joint" in err.value.reason


def test_overlong_stroke_and_unknown_joint_are_refused():
    params = _params()
    dead = list(params["hydraulics.dead_length_m"])
    dead[0] = 1.0
    with pytest.raises(ConfigError, match="stroke") as err:
        config_from_params({**params, "hydraulics.dead_length_m": dead})
    assert err.value.key == "hydraulics.max_length_m[0]"
    with pytest.raises(ConfigError) as err:
        config_from_params(_params(**{"hydraulics.four_bar_joints": ["arm_9_joint"]}))
    assert err.value.key == "hydraulics.four_bar_joints"


def _eq8(q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
    return (np.abs(q_to - q_from) / np.arange(1, q_from.size + 1)).sum(axis=-1)


def test_eq8_and_oil_volume_order_candidates_differently(cfg46):
    model = cfg46.hydraulics
    start = np.deg2rad([0.0, 30.0, 90.0, 90.0, 100.0, 120.0])
    deltas = np.deg2rad([
        [40.0, 0.0, 0.0, 0.0, 0.0, 0.0],    # slew only: no cylinder oil, large f1 weight 1/1
        [0.0, 10.0, 0.0, 0.0, 0.0, 0.0],    # arm 1 up: the largest cylinder
        [0.0, 0.0, 0.0, 0.0, 0.0, 40.0],    # arm 5: small cylinder, f1 weight 1/6
        [0.0, 0.0, 0.0, 0.0, 0.0, -40.0],   # the same |dtheta| the other way round
    ])
    candidates = start + deltas
    f1 = _eq8(start, candidates)
    oil = model.oil_volume_between(start, candidates)
    assert not np.array_equal(np.argsort(f1, kind="stable"), np.argsort(oil, kind="stable"))
    assert f1[0] > f1[1] and oil[0] < oil[1]
    # Eq. 8 is symmetric in the direction, the oil is not (piston vs annulus side).
    assert f1[2] == pytest.approx(f1[3]) and oil[2] != pytest.approx(oil[3])


def test_oil_volume_is_vectorised_over_a_swarm(cfg46):
    model = cfg46.hydraulics
    rng = np.random.default_rng(3)
    lo, hi = cfg46.boom.joint_min, cfg46.boom.joint_max
    swarm = lo + (hi - lo) * rng.random((64, 6))
    start = cfg46.boom.transport_pose
    volumes = model.oil_volume_between(start, swarm)
    one_by_one = np.array([model.oil_volume_between(start, q[None])[0] for q in swarm])
    assert volumes.shape == (64,) and np.allclose(volumes, one_by_one)
    assert np.all(volumes > 0)
