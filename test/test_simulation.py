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

"""The simulated boom without ROS (boom_planner.simulation): bounds, replacement, stops, events."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boom_planner.config import default_config_path, load_config
from boom_planner.kinematics import outlet
from boom_planner.simulation import (
    BoomSimulation,
    Command,
    CommandLimits,
    HalfPairing,
    Reference,
    Refused,
    check_reference,
    check_stamp,
    stamp_key,
)

CONFIG = load_config(default_config_path())
Q0 = np.deg2rad([0.0, 60.0, 150.0, 170.0, 180.0, 180.0])     # deployed, 22 m up
TOL = math.radians(5.0)
TICK = 0.01          # wall s per step
SCALE = 10.0         # time_scale


def ramp(q_from: np.ndarray, q_to: np.ndarray, duration: float, n: int = 51) -> Reference:
    """A straight joint trajectory with a smooth (cosine) speed profile."""
    t = np.linspace(0.0, duration, n)
    s = 0.5 - 0.5 * np.cos(np.pi * t / duration)
    q = q_from + np.outer(s, q_to - q_from)
    return Reference(t, q, np.gradient(q, t, axis=0))


def command(ref: Reference, stamp: float, source: str = "joints") -> Command:
    cylinders = None
    if source == "cylinders" and ref.size:
        cyl = CONFIG.hydraulics.cylinder_trajectory(ref.t, ref.positions, ref.velocities)
        cylinders = Reference(ref.t, cyl.stroke, cyl.rod_speed, cyl.valve_current)
    elif source == "cylinders":
        cylinders = Reference(np.zeros(0), np.zeros((0, CONFIG.boom.n_arms)))
    return Command(stamp_key(stamp), stamp, ref, cylinders)


def empty(stamp: float) -> Command:
    return Command(stamp_key(stamp), stamp, Reference(np.zeros(0), np.zeros((0, 6))))


def make(source: str = "joints", q0: np.ndarray = Q0) -> BoomSimulation:
    return BoomSimulation(CONFIG, q0, source, 0.5, TOL, CommandLimits(), SCALE)


def run(sim: BoomSimulation, now: float, wall: float) -> tuple[float, list, list]:
    """Step ``wall`` seconds; (new now, joint angles per tick, events)."""
    qs, events = [], []
    for _ in range(int(round(wall / TICK))):
        now += TICK
        sim.step(TICK * sim.time_scale, now)
        qs.append(sim.q.copy())
        events += sim.drain_events()
    return now, qs, events


def kinds(events) -> list[tuple[str, str, str]]:
    return [(e.kind, e.key, e.reason) for e in events]


# ---- bounds ---------------------------------------------------------------------------------
def test_out_of_limit_slew_is_refused_whole_naming_the_joint_and_value():
    target = Q0.copy()
    target[0] = math.radians(300.0)
    with pytest.raises(Refused) as info:
        check_reference(ramp(Q0, target, 20.0), "joints", CONFIG, CommandLimits())
    assert info.value.reason == "limits"
    assert "slew_joint" in info.value.message and "300.00 deg" in info.value.message


def test_stroke_outside_its_range_is_refused():
    cyl = command(ramp(Q0, Q0, 5.0), 1.0, "cylinders").cylinders
    cyl.positions[3, 2] = 5.0
    with pytest.raises(Refused) as info:
        check_reference(cyl, "cylinders", CONFIG, CommandLimits())
    assert info.value.reason == "limits" and "cylinder_3" in info.value.message


def test_too_many_points_and_too_long_are_refused():
    with pytest.raises(Refused) as info:
        check_reference(ramp(Q0, Q0, 10.0, n=2001), "joints", CONFIG, CommandLimits())
    assert info.value.reason == "too_long" and "2001 points" in info.value.message
    with pytest.raises(Refused) as info:
        check_reference(ramp(Q0, Q0, 601.0), "joints", CONFIG, CommandLimits())
    assert info.value.reason == "too_long" and "601.0 s" in info.value.message


def test_below_ground_is_refused_naming_the_point():
    check_reference(ramp(Q0, Q0, 30.0), "joints", CONFIG, CommandLimits(ground_depth=3.8))
    down = Q0.copy()
    down[1] = 0.0                     # arm 1 horizontal, arms 2..5 hang down from its end
    down[2:] = np.deg2rad([60.0, 180.0, 180.0, 180.0])
    with pytest.raises(Refused) as info:
        check_reference(ramp(Q0, down, 30.0), "joints", CONFIG, CommandLimits(ground_depth=3.8))
    assert info.value.reason == "ground" and "below the ground" in info.value.message
    check_reference(ramp(Q0, down, 30.0), "joints", CONFIG, CommandLimits(ground_depth=50.0))


def test_stamps_older_or_further_ahead_than_max_age_are_stale_and_zero_is_now():
    limits = CommandLimits(max_age=5.0)
    check_stamp(0.0, 1000.0, limits)
    check_stamp(996.0, 1000.0, limits)
    for stamp in (994.0, 1006.0):
        with pytest.raises(Refused) as info:
            check_stamp(stamp, 1000.0, limits)
        assert info.value.reason == "stale"


# ---- start, finish, hold ---------------------------------------------------------------------
@pytest.mark.parametrize("source", ["joints", "cylinders"])
def test_trajectory_accepted_started_finished_at_its_end(source):
    sim = make(source)
    target = Q0 + np.deg2rad([10.0, 3.0, -4.0, 0.0, 0.0, 0.0])
    assert sim.submit(command(ramp(Q0, target, 10.0), 100.0, source), 100.0)
    assert [e.kind for e in sim.drain_events()] == ["accepted", "started"]
    now, _, events = run(sim, 100.0, 3.0)
    assert [e.kind for e in events] == ["finished"]
    assert not sim.busy
    error = float(events[0].values["outlet_error_m"])
    assert error == pytest.approx(np.linalg.norm(sim.outlet() - outlet(CONFIG.boom, target)),
                                  abs=1e-4)
    assert error < 0.02
    q_rest = sim.q.copy()
    run(sim, now, 0.5)                 # at rest: nothing moves, nothing is integrated
    assert np.array_equal(sim.q, q_rest)


@pytest.mark.parametrize("source", ["joints", "cylinders"])
def test_empty_trajectory_decelerates_within_the_limits_and_holds(source):
    sim = make(source)
    target = Q0 + np.deg2rad([40.0, 10.0, 0.0, 0.0, 0.0, 0.0])
    sim.submit(command(ramp(Q0, target, 30.0), 100.0, source), 100.0)
    now, _, _ = run(sim, 100.0, 1.0)                   # 10 s into 30: at speed
    speed = np.abs(sim.qd).max()
    assert speed > math.radians(1.0)
    sim.submit(empty(now), now)
    events = sim.drain_events()
    assert kinds(events)[:3] == [("accepted", stamp_key(now), ""),
                                 ("aborted", stamp_key(100.0), "replaced"),
                                 ("started", stamp_key(now), "")]
    now, qs, later = run(sim, now, 2.0)
    assert [e.kind for e in later] == ["finished"] and not sim.busy
    dt = TICK * SCALE
    qd = np.diff(np.array(qs), axis=0) / dt
    if source == "joints":      # the reference itself: exactly within the limits
        assert np.all(np.abs(np.diff(qd, axis=0)) / dt <= CONFIG.trajectory.max_acceleration
                      * 1.05 + 1e-9)
    assert np.abs(sim.q - qs[-1]).max() < 1e-9 and np.abs(qd[-5:]).max() < math.radians(0.05)
    assert np.abs(sim.q - target).max() > math.radians(5.0)     # stopped on the way


def test_start_offset_refused_and_the_current_trajectory_continues():
    sim = make()
    sim.submit(command(ramp(Q0, Q0 + np.deg2rad([20, 0, 0, 0, 0, 0]), 10.0), 100.0), 100.0)
    sim.drain_events()
    far = Q0 + np.deg2rad([0.0, 10.0, 0.0, 0.0, 0.0, 0.0])
    assert not sim.submit(command(ramp(far, far, 5.0), 100.1), 100.1)
    events = sim.drain_events()
    assert kinds(events) == [("refused", stamp_key(100.1), "start_offset")]
    assert "arm_1_joint" in events[0].message
    assert sim.active.key == stamp_key(100.0)


# ---- replacement -----------------------------------------------------------------------------
def test_future_stamp_switches_at_the_stamp_with_continuous_positions():
    sim = make()
    first = ramp(Q0, Q0 + np.deg2rad([30.0, 8.0, 0.0, 0.0, 0.0, 0.0]), 20.0)
    sim.submit(command(first, 100.0), 100.0)
    now, _, _ = run(sim, 100.0, 0.5)
    switch = now + 0.5                                  # the handover, 5 s simulated into first
    tau = (switch - 100.0) * SCALE
    q_h = first.at(tau, first.positions)
    second = ramp(q_h, Q0 + np.deg2rad([-10.0, 15.0, 0.0, 0.0, 0.0, 0.0]), 15.0)
    sim.submit(command(second, switch), now)
    assert kinds(sim.drain_events()) == [("accepted", stamp_key(switch), "")]
    before = []
    while now + TICK < switch - 1e-9:                   # the old trajectory runs to the stamp
        now, qs, events = run(sim, now, TICK)
        assert not events
        assert np.allclose(qs[-1], first.at((now - 100.0) * SCALE, first.positions))
        before.append(qs[-1])
    now, qs, events = run(sim, now, 0.2)
    assert kinds(events)[:2] == [("aborted", stamp_key(100.0), "replaced"),
                                 ("started", stamp_key(switch), "")]
    # Continuous: the step across the switch is no larger than the steps around it.
    steps = np.abs(np.diff(np.array(before[-3:] + qs[:3]), axis=0)).max(axis=1)
    assert steps.max() <= 1.5 * steps[0] + 1e-9
    assert np.allclose(qs[-1], second.at((now - switch) * SCALE, second.positions))


def test_a_newer_pending_trajectory_replaces_the_older_one():
    sim = make()
    sim.submit(command(ramp(Q0, Q0, 5.0), 101.0), 100.0)
    sim.submit(command(ramp(Q0, Q0, 5.0), 100.5), 100.0)
    assert kinds(sim.drain_events()) == [("accepted", stamp_key(101.0), ""),
                                         ("accepted", stamp_key(100.5), ""),
                                         ("aborted", stamp_key(101.0), "replaced")]
    run(sim, 100.0, 0.6)
    assert sim.active.key == stamp_key(100.5) and sim.pending is None


def test_a_late_replacement_is_sampled_time_aligned():
    sim = make()
    first = ramp(Q0, Q0 + np.deg2rad([30.0, 0.0, 0.0, 0.0, 0.0, 0.0]), 20.0)
    sim.submit(command(first, 100.0), 100.0)
    now, _, _ = run(sim, 100.0, 0.5)
    stamp = now - 0.2                                    # 2 s simulated late
    q_s = first.at((stamp - 100.0) * SCALE, first.positions)
    second = ramp(q_s, q_s + np.deg2rad([0.0, 8.0, 0.0, 0.0, 0.0, 0.0]), 10.0)
    assert sim.submit(command(second, stamp), now)
    assert sim.tau == pytest.approx(2.0)


def test_a_switch_far_from_the_boom_is_refused_and_the_boom_stops_smoothly():
    sim = make()
    sim.submit(command(ramp(Q0, Q0 + np.deg2rad([30.0, 0, 0, 0, 0, 0]), 20.0), 100.0), 100.0)
    now, _, _ = run(sim, 100.0, 0.5)
    far = Q0 + np.deg2rad([-20.0, 0, 0, 0, 0, 0])
    sim.submit(command(ramp(far, far, 5.0), now + 0.2), now)
    sim.drain_events()
    now, qs, events = run(sim, now, 2.0)
    assert kinds(events)[:2] == [("refused", stamp_key(now - 1.8), "start_offset"),
                                 ("aborted", stamp_key(100.0), "replaced")]
    assert not sim.busy and np.abs(sim.qd).max() == 0.0


# ---- stop and dead-man ------------------------------------------------------------------------
def test_dead_man_stops_within_its_budget_and_drops_the_pending_trajectory():
    sim = make()
    sim.submit(command(ramp(Q0, Q0 + np.deg2rad([40.0, 0, 0, 0, 0, 0]), 20.0), 100.0), 100.0)
    now, _, _ = run(sim, 100.0, 1.0)
    sim.submit(command(ramp(Q0, Q0, 5.0), now + 3.0), now)
    sim.drain_events()
    assert sim.dead_man(budget=0.5 * SCALE, now=now)
    assert kinds(sim.drain_events()) == [("aborted", stamp_key(now + 3.0), "dead_man"),
                                         ("aborted", stamp_key(100.0), "dead_man")]
    now, qs, events = run(sim, now, 0.6)
    assert not sim.busy and events == [] and sim.pending is None
    assert np.abs(np.diff(np.array(qs[-5:]), axis=0)).max() == 0.0


def test_estop_aborts_holds_at_once_and_refuses_until_resume():
    sim = make()
    sim.submit(command(ramp(Q0, Q0 + np.deg2rad([20.0, 0, 0, 0, 0, 0]), 10.0), 100.0), 100.0)
    now, _, _ = run(sim, 100.0, 0.3)
    sim.drain_events()
    sim.stop()
    assert kinds(sim.drain_events()) == [("aborted", stamp_key(100.0), "stop")]
    held = sim.q.copy()
    now, _, _ = run(sim, now, 0.2)
    assert np.array_equal(sim.q, held)
    assert not sim.submit(command(ramp(held, held, 5.0), now), now)
    assert kinds(sim.drain_events()) == [("refused", stamp_key(now), "stopped")]
    assert sim.resume() and not sim.resume()
    assert sim.submit(command(ramp(held, held, 5.0), now), now)


def test_halves_pair_by_stamp_and_another_stamp_replaces_the_waiting_half():
    pairing = HalfPairing()
    joints = ramp(Q0, Q0, 5.0)
    cylinders = command(joints, 1.0, "cylinders").cylinders
    assert pairing.offer("joints", "1.000000000", 1.0, joints) is None
    assert pairing.offer("cylinders", "2.000000000", 2.0, cylinders) is None
    paired = pairing.offer("joints", "2.000000000", 2.0, joints)
    assert paired.key == "2.000000000" and paired.cylinders is cylinders
    assert paired.joints is joints and paired.source == "cylinders"
