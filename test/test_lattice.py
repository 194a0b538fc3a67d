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

"""The arm-joint lattice: free nodes, fewest-step chains, repairs of blocked legs."""

from dataclasses import replace

import numpy as np
import pytest

from boom_planner.collision import CollisionModel
from boom_planner.config import load_config
from boom_planner.kinematics import planar_points
from boom_planner.budget import LatticeBudget
from boom_planner.lattice import FAMILY_BLOCKED_LEGS, PlanarLattice, build_lattice, ground_floor
from boom_planner.lattice_cache import LatticeStore
from boom_planner.scene import Scene, load_scene

CONFIG46 = load_config("config/boom_46m.yaml")
BOOM = CONFIG46.boom
POWER_LINE = load_scene("config/scenes/power_line.yaml", 0.5, "industry")
GROUND = next(o for o in POWER_LINE.obstacles if o.kind == "ground")
BUDGET = LatticeBudget()
STORE = LatticeStore()


@pytest.fixture(scope="module")
def lattice():
    return STORE.get(BOOM, CONFIG46.collision, POWER_LINE)


def test_free_nodes_keep_the_ground_and_cross_no_arms(lattice, rng=np.random.default_rng(3)):
    nodes = rng.choice(lattice.size, 4000, replace=False)
    q = lattice.configurations(nodes, 0.0)
    crossing = CollisionModel(BOOM, Scene(), CONFIG46.collision).self_collisions(q)
    lowest = planar_points(BOOM, q)[..., 1].min(axis=1) - BOOM.link_radius
    expected = ~crossing & (lowest >= GROUND.z + GROUND.clearance + BUDGET.margin)
    np.testing.assert_array_equal(lattice.free[nodes], expected)
    assert 0.05 < expected.mean() < 0.5          # both kinds are sampled


def test_hub_is_the_raised_stretched_boom_and_free(lattice):
    hub = lattice.configurations([lattice.hub], 0.0)[0]
    np.testing.assert_allclose(np.rad2deg(hub[1:]), [80, 180, 180, 180, 180])
    assert lattice.free[lattice.hub]


def test_a_chain_steps_one_joint_one_lattice_step_over_free_nodes(lattice):
    start = np.deg2rad([0, 40, 20, 120, 80, 110])
    sources = lattice.cell_corners(start)
    chain = lattice.search(sources, lattice.hub)
    assert chain[0] in sources and chain[-1] == lattice.hub
    assert lattice.free[chain].all()
    steps = np.diff(np.rad2deg(lattice.configurations(chain, 0.0)), axis=0)
    np.testing.assert_allclose(np.abs(steps).sum(axis=1), BUDGET.step_deg)
    assert ((np.abs(steps) > 1e-9).sum(axis=1) == 1).all()


def test_a_chain_keeps_out_of_avoided_and_inadmissible_nodes(lattice):
    start = np.deg2rad([0, 40, 20, 120, 80, 110])
    sources = lattice.cell_corners(start)
    first = lattice.search(sources, lattice.hub)
    avoid = {int(first[len(first) // 2])}
    second = lattice.search(sources, lattice.hub, avoid)
    assert second is not None and not avoid & set(second.tolist())

    def hub_last_at_80(nodes):  # arm 1 below 80 deg everywhere but at the hub itself
        low = lattice.configurations(nodes, 0.0)[:, 1] < np.deg2rad(80.0) - 1e-9
        return low | (nodes == lattice.hub)

    elevations = np.rad2deg(lattice.configurations(first, 0.0)[:, 1])
    assert (elevations[:-1] >= 80.0 - 1e-9).sum() > 1        # the plain chain uses them
    third = lattice.search(sources, lattice.hub, admissible=hub_last_at_80)
    q = np.rad2deg(lattice.configurations(third, 0.0))
    assert (q[:-1, 1] < 80.0 - 1e-9).all()
    np.testing.assert_allclose(q[-2, 2:], q[-1, 2:])          # the last step raises arm 1


def test_search_says_none_when_the_target_is_walled_off(lattice):
    start = np.deg2rad([0, 40, 20, 120, 80, 110])
    around_hub = lambda nodes: nodes == lattice.hub                   # noqa: E731
    assert lattice.search(lattice.cell_corners(start), lattice.hub,
                          admissible=around_hub) is None


COARSE = LatticeBudget(step_deg=30.0)


def test_one_lattice_per_boom_and_ground():
    store = LatticeStore()
    first = store.get(BOOM, CONFIG46.collision, POWER_LINE, COARSE)
    assert store.get(BOOM, CONFIG46.collision, POWER_LINE, COARSE) is first
    no_ground = store.get(BOOM, CONFIG46.collision, Scene(), COARSE)
    assert no_ground is not first and no_ground.free.sum() > first.free.sum()


@pytest.mark.parametrize("scene", [POWER_LINE, Scene()], ids=["ground", "no_ground"])
def test_the_joint_by_joint_build_frees_exactly_the_clear_configurations(scene):
    budget = LatticeBudget(step_deg=20.0)
    floor = ground_floor(scene)
    lattice = build_lattice(BOOM, CONFIG46.collision, floor, budget)
    q = lattice.configurations(np.arange(lattice.size), 0.0)
    lowest = floor + budget.margin + BOOM.link_radius
    whole = (planar_points(BOOM, q)[..., 1].min(axis=1) >= lowest) & (
        CollisionModel(BOOM, Scene(), CONFIG46.collision).crossing_depth(q) <= 0.0)
    assert 0 < whole.sum() < lattice.size
    assert np.array_equal(lattice.free, whole)


def test_a_cancelled_build_returns_none_and_keeps_nothing():
    store = LatticeStore()
    other = load_config("config/paper_sim.yaml")
    small_batches = LatticeBudget(step_deg=30.0, build_batch=500)
    assert store.get(other.boom, other.collision, POWER_LINE, small_batches,
                     cancelled=lambda: True) is None
    calls = []
    built = store.get(other.boom, other.collision, POWER_LINE, small_batches,
                      cancelled=lambda: bool(calls.append(1)))
    assert built is not None and len(calls) > 1           # polled between batches
    assert store.get(other.boom, other.collision, POWER_LINE, small_batches) is built


def test_an_inadmissible_target_is_refused_before_searching(lattice):
    seen = []

    def all_but_the_hub(nodes):
        seen.append(len(nodes))
        return nodes != lattice.hub

    start = np.deg2rad([0, 40, 20, 120, 80, 110])
    assert lattice.search(lattice.cell_corners(start), lattice.hub,
                          admissible=all_but_the_hub) is None
    assert seen == [1]                  # only the target was screened


def free_neighbours(lattice, node):
    """The free nodes one lattice step of one joint from ``node`` (written out here, apart from
    the search's own stepping)."""
    out = []
    for d, stride in enumerate(lattice.strides):
        coordinate = (node // int(stride)) % lattice.shape[d]
        for sign in (-1, 1):
            if 0 <= coordinate + sign < lattice.shape[d] and lattice.free[node + sign * stride]:
                out.append(node + sign * int(stride))
    return out


def test_distances_to_the_hub_are_breadth_first_steps(lattice, rng=np.random.default_rng(4)):
    distance = lattice.distances_to(lattice.hub)
    assert distance[lattice.hub] == 0 and (distance[~lattice.free] == -1).all()
    nodes = rng.choice(np.flatnonzero(distance > 0), 300, replace=False)
    for node in nodes:           # one neighbour a step nearer, none two steps nearer
        around = distance[free_neighbours(lattice, int(node))]
        assert around.min() == distance[node] - 1 and (around >= distance[node] - 1).all()


def test_distance_maps_to_other_targets_are_kept_only_for_the_last_few(
        rng=np.random.default_rng(6)):
    """A meeting point's distance map (~8 MB each) is computed for it, correct, and only the
    last :attr:`.LatticeBudget.kept_maps` of them stay with the lattice; the hub's stays, and
    those kept for good stay when the others are forgotten."""
    shared = STORE.get(BOOM, CONFIG46.collision, POWER_LINE)
    lattice = PlanarLattice(shared.axes, shared.free, BUDGET)
    hub = lattice.distances_to(lattice.hub)
    targets = [int(t) for t in rng.choice(np.flatnonzero(hub > 0), BUDGET.kept_maps + 2,
                                          replace=False)]
    distance_maps_before = []
    for target in targets:
        distance = lattice.distances_to(target)
        distance_maps_before.append(distance)
        assert distance[target] == 0 and (distance[~lattice.free] == -1).all()
        node = int(rng.choice(np.flatnonzero(distance > 0)))
        assert distance[free_neighbours(lattice, node)].min() == distance[node] - 1
    assert set(lattice._distances) == {lattice.hub, *targets[-BUDGET.kept_maps:]}
    assert lattice.distances_to(lattice.hub) is hub
    recent = lattice.distances_to(targets[-BUDGET.kept_maps])      # asked again: kept longest
    lattice.distances_to(targets[0])
    assert lattice.distances_to(targets[-BUDGET.kept_maps]) is recent
    lattice.keep(targets[1])                      # (as the stack's: kept for good once made)
    kept = lattice.distances_to(targets[1])
    lattice.forget_maps()                         # (a benchmark's plans from the same state)
    assert set(lattice._distances) == {lattice.hub, targets[1]}
    assert lattice.distances_to(lattice.hub) is hub and lattice.distances_to(targets[1]) is kept
    assert (lattice.distances_to(targets[0]) == distance_maps_before[0]).all()


def test_a_descent_steps_from_the_nearest_source_to_the_target_in_fewest_steps(
        lattice, rng=np.random.default_rng(5)):
    distance = lattice.distances_to(lattice.hub)
    connected = np.flatnonzero(distance > 0)
    for _ in range(50):
        sources = rng.choice(connected, 3, replace=False)
        chain = lattice.descent(np.append(sources, np.flatnonzero(~lattice.free)[:1]),
                                lattice.hub)
        assert chain[0] == sources[np.argmin(distance[sources])] and chain[-1] == lattice.hub
        assert len(chain) == distance[chain[0]] + 1 and lattice.free[chain].all()
        for a, b in zip(chain[:-1], chain[1:]):
            assert int(b) in free_neighbours(lattice, int(a))
    assert lattice.descent(np.flatnonzero(lattice.free & (distance < 0))[:2], lattice.hub) is None


def test_a_region_is_closed_only_when_every_passable_step_out_was_followed(lattice):
    """Breadth-first through the steps a mask lets pass: a node is one region with the nodes
    its passable steps reach, whichever way round they are reached."""
    node = int(np.flatnonzero(lattice.distances_to(lattice.hub) > 3)[0])
    around = np.array(free_neighbours(lattice, node))
    only_out = lambda origins, nodes: (origins == node) & np.isin(nodes, around[:2])  # noqa: E731
    assert lattice.region(np.array([node]), lattice.hub, only_out, 100) == 3
    assert lattice.region(np.array([node]), lattice.hub, lambda o, n: n < 0, 100) == 1
    assert lattice.region(np.array([], dtype=np.int64), lattice.hub, only_out, 100) == 0
    every = lambda origins, nodes: np.ones(len(nodes), dtype=bool)  # noqa: E731
    assert lattice.region(np.array([node]), lattice.hub, every, 50) is None    # over the limit
    near = int(np.flatnonzero(lattice.distances_to(lattice.hub) == 1)[0])
    assert lattice.region(np.array([near]), lattice.hub, every, 10 ** 6) is None   # the hub
    np.testing.assert_array_equal(lattice.closed_region(np.array([node]), lattice.hub,
                                                        only_out, 100),
                                  np.sort(np.append(around[:2], node)))


def test_a_closed_region_pass_stops_at_the_wave_after_it_is_cancelled(lattice):
    """The breadth-first pass of a closed region asks ``cancelled`` once a wave and gives None
    from the first wave it is true at (a carrier's region may hold 100 000 nodes)."""
    node = int(np.flatnonzero(lattice.distances_to(lattice.hub) > 3)[0])
    below = lambda origins, nodes: nodes < node + 10 ** 5  # noqa: E731
    waves = []

    def cancelled_at_third():
        waves.append(len(waves))
        return len(waves) > 3

    assert lattice.closed_region(np.array([node]), lattice.hub, below, 10 ** 6,
                                 cancelled_at_third) is None
    assert len(waves) == 4


@pytest.mark.parametrize("single", [0, BUDGET.single_expansions, 10 ** 6],
                         ids=["batches", "both", "singly"])
@pytest.mark.parametrize("walled", [False, True])
def test_chains_have_the_fewest_steps_breadth_first_waves_find(lattice, walled, single):
    """A* (greed 1) with the lattice distances, node by node first, then in batches (or all one
    way), finds chains as short as breadth-first waves over the admissible nodes; with arm 1
    kept below 80 deg (the hub at 80) the distances underestimate.  A greedier search's chains
    are no shorter."""
    greedy = lattice
    lattice = PlanarLattice(greedy.axes, greedy.free,
                            replace(BUDGET, greed=1, single_expansions=single),
                            {greedy.hub: greedy.distances_to(greedy.hub)})
    arm1 = lattice.axes[0]

    def below_80(nodes):
        low = arm1[(nodes // lattice.strides[0]) % lattice.shape[0]] < np.deg2rad(80.0) - 1e-9
        return low | (nodes == lattice.hub)

    asked = []

    def recorded(nodes):                            # what a search asks about, call by call
        asked.append(nodes.copy())
        return below_80(nodes)

    admissible = recorded if walled else None
    usable = lattice.free & below_80(np.arange(lattice.size)) if walled else lattice.free
    rng = np.random.default_rng(9)
    connected = np.flatnonzero(lattice.distances_to(lattice.hub) > 0)
    for q in lattice.configurations(rng.choice(connected, 6, replace=False), 0.0):
        sources = lattice.cell_corners(q)
        asked.clear()
        chain = lattice.search(sources, lattice.hub, admissible=admissible)
        if walled:                    # each node asked about once, every one it goes through
            every = np.concatenate(asked)
            assert np.unique(every).size == every.size
            assert np.isin(chain[1:], every).all()
        fewest = lattice.waves(sources, usable)[lattice.hub]
        assert fewest > 0 and len(chain) - 1 == fewest
        assert len(greedy.search(sources, lattice.hub, admissible=admissible)) - 1 >= fewest
        assert chain[0] in sources and lattice.free[chain].all()
        if walled:       # (sources are the caller's: it verified the legs to them)
            assert below_80(chain[1:]).all()


def test_a_wide_search_expands_each_node_once_and_every_node_it_reaches(lattice):
    """A search walled off from its target (arm 1 held in its two lowest lattice steps, arm 2 in
    its eight lowest: the hub is out of reach) expands past :attr:`.LatticeBudget.wide_after`
    nodes: each reachable admissible node exactly once (none reopened, none left out), so the
    search ends exhausted, as breadth-first waves over those nodes would."""
    index = [(np.arange(lattice.size) // lattice.strides[d]) % lattice.shape[d] for d in (0, 1)]
    usable = lattice.free & (index[0] < 2) & (index[1] < 8)
    expanded = []
    stepped, moved = lattice._step, lattice._moves_of

    def recorded(nodes):                        # a numpy round's expansions
        expanded.append(nodes)
        return stepped(nodes)

    def recorded_single(node, axes):            # one of the first, one node at a time
        expanded.append(np.array([node]))
        return moved(node, axes)

    rng = np.random.default_rng(2)
    source = rng.choice(np.flatnonzero(usable & (lattice.distances_to(lattice.hub) > 0)), 1)
    lattice._step, lattice._moves_of = recorded, recorded_single
    try:
        found = lattice.search(source, lattice.hub,
                               admissible=lambda nodes: usable[nodes] | (nodes == lattice.hub))
    finally:
        del lattice._step, lattice._moves_of
    expanded = np.concatenate(expanded)
    region = np.flatnonzero(lattice.waves(source, usable) >= 0)
    assert found is None
    assert expanded.size > lattice.budget.wide_after      # (wide: its batches span keys)
    assert np.unique(expanded).size == expanded.size
    assert np.array_equal(np.sort(expanded), region)


def test_a_blocked_leg_is_searched_round_from_where_it_began(lattice):
    start = np.deg2rad([0, 40, 20, 120, 80, 110])
    sources = lattice.cell_corners(start)
    plain = lattice.search(sources, lattice.hub)
    first, second = len(plain) // 3, 2 * len(plain) // 3
    blocked = {int(plain[first]), int(plain[second])}
    found_clear = set()

    def first_blocked(legs):
        assert not found_clear & set(legs)      # a leg found clear is not asked about again
        for k, (a, b) in enumerate(legs):
            if b in blocked:
                return k
            found_clear.add((a, b))
        return None

    chain = lattice.search(sources, lattice.hub, first_blocked=first_blocked)
    assert chain is not None and not blocked & set(chain.tolist())
    np.testing.assert_array_equal(chain[:first - 1], plain[:first - 1])    # kept up to there
    steps = np.diff(np.rad2deg(lattice.configurations(chain, 0.0)), axis=0)
    assert ((np.abs(steps) > 1e-9).sum(axis=1) == 1).all()                # lattice steps
    assert set(zip(chain[:-1].tolist(), chain[1:].tolist())) <= found_clear
    assert lattice.search(sources, lattice.hub, first_blocked=lambda legs: 0) is None


@pytest.mark.parametrize("repairs", [BUDGET.repairs, 1])
def test_a_node_every_leg_out_of_is_blocked_is_left_out_after_two(lattice, repairs):
    """Also once the repairs search from the sources again (after ``repairs`` of them)."""
    start = np.deg2rad([0, 40, 20, 120, 80, 110])
    sources = lattice.cell_corners(start)
    plain = lattice.search(sources, lattice.hub)
    trap = int(plain[len(plain) // 2])
    calls = []

    def first_blocked(legs):
        calls.append(len(legs))
        return next((k for k, (a, _) in enumerate(legs) if a == trap), None)

    chain = lattice.search(sources, lattice.hub, first_blocked=first_blocked, repairs=repairs)
    assert chain is not None and trap not in chain.tolist()
    assert len(calls) == 3             # blocked, blocked again, then round it


def test_a_family_of_legs_blocked_again_and_again_is_left_out_at_once(lattice):
    """Legs blocked for what depends on some joints alone (two arms crossing: the interior
    angles between them) are blocked by the same step from every node with those joints'
    indices.  Told so (``held_by``), the search leaves out every such step once
    ``FAMILY_BLOCKED_LEGS`` of them were blocked and then finds its chain at once, or finds
    none; without, its repairs creep from node to node of the family.  A family blocked only
    once changes nothing."""
    start = np.deg2rad([0, 40, 20, 120, 80, 110])
    sources = lattice.cell_corners(start)
    plain = lattice.search(sources, lattice.hub)
    arm1 = int(lattice.strides[0])              # (a family ignores arm 1, as crossings do)
    legs = [leg for leg in zip(plain[:-1].tolist(), plain[1:].tolist())
            if abs(leg[1] - leg[0]) != arm1]
    a, b = legs[len(legs) // 2]
    joints = tuple(range(1, len(lattice.shape)))
    index = lattice.indices(a)

    def in_family(leg):
        at, to = leg
        return to - at == b - a and (lattice.indices(at)[list(joints)]
                                     == index[list(joints)]).all()

    def searched(held_by, blocked):
        calls = []

        def first_blocked(chain_legs):
            calls.append(len(chain_legs))
            return next((k for k, leg in enumerate(chain_legs) if blocked(leg)), None)
        chain = lattice.search(sources, lattice.hub, first_blocked=first_blocked,
                               held_by=held_by)
        return chain, len(calls)

    told = lambda leg: joints if in_family(leg) else None  # noqa: E731
    chain, calls = searched(told, in_family)
    assert chain is not None and calls <= FAMILY_BLOCKED_LEGS + 1
    assert not any(in_family(leg) for leg in zip(chain[:-1].tolist(), chain[1:].tolist()))
    once = lambda leg: leg == (a, b)  # noqa: E731
    np.testing.assert_array_equal(searched(told, once)[0], searched(None, once)[0])
    # A family that walls the way (the step of joint d from its index at a, whatever the
    # others): found so after FAMILY_BLOCKED_LEGS blocked legs; without being told, only after
    # repairs that creep through it one node at a time.
    d = int(np.flatnonzero(np.abs(b - a) == lattice.strides)[0])
    wall = lambda leg: (leg[1] - leg[0] == b - a  # noqa: E731
                        and lattice.indices(leg[0])[d] == index[d])
    assert searched(lambda leg: (d,) if wall(leg) else None, wall) == (None, FAMILY_BLOCKED_LEGS)
    untold, creeping = searched(None, wall)
    assert untold is None and creeping > 10


def test_the_nodes_alike_at_some_joints_are_all_nodes_with_those_indices(lattice):
    node = int(lattice.hub)
    alike = lattice.alike(node, (1, 3))
    index = lattice.indices(alike)
    hub = np.array([(node // stride) % size
                    for stride, size in zip(lattice.strides, lattice.shape)])
    assert (index[:, [1, 3]] == hub[[1, 3]]).all()
    assert alike.size == lattice.size // (lattice.shape[1] * lattice.shape[3])
    assert np.unique(alike).size == alike.size and node in alike


def test_warm_up_builds_the_lattice_a_later_plan_finds_built():
    from boom_planner.budget import SearchBudget
    from boom_planner.planner import Planner
    store = LatticeStore()
    planner = Planner(CONFIG46, POWER_LINE, budget=SearchBudget(lattice=COARSE), lattices=store)
    assert planner.warm_up(cancelled=lambda: True) is False
    assert store.get(BOOM, CONFIG46.collision, POWER_LINE, COARSE, cancelled=lambda: True) is None
    assert planner.warm_up() is True
    built = store.get(BOOM, CONFIG46.collision, POWER_LINE, COARSE, cancelled=lambda: True)
    assert built is not None and built.distances_to(built.hub)[built.hub] == 0


def test_a_lattice_saved_to_disk_is_loaded_by_the_next_store(tmp_path):
    first = LatticeStore(tmp_path)
    built = first.get(BOOM, CONFIG46.collision, POWER_LINE, COARSE)
    files = list(tmp_path.glob("lattice-*.npz"))
    assert len(files) == 1 and not list(tmp_path.glob("*.tmp"))
    # a fresh store (a fresh process) loads it: a build would be stopped by ``cancelled``
    loaded = LatticeStore(tmp_path).get(BOOM, CONFIG46.collision, POWER_LINE, COARSE,
                                        cancelled=lambda: True)
    assert loaded is not None and loaded is not built
    np.testing.assert_array_equal(loaded.free, built.free)
    assert loaded.hub == built.hub
    np.testing.assert_array_equal(loaded.distances_to(loaded.hub), built.distances_to(built.hub))
    # another ground is another file
    LatticeStore(tmp_path).get(BOOM, CONFIG46.collision, Scene(), COARSE)
    assert len(list(tmp_path.glob("lattice-*.npz"))) == 2


def test_a_corrupt_or_foreign_cache_file_is_rebuilt_with_a_log_line(tmp_path, caplog):
    built = LatticeStore(tmp_path).get(BOOM, CONFIG46.collision, POWER_LINE, COARSE)
    (path,) = tmp_path.glob("lattice-*.npz")
    path.write_bytes(b"not a lattice")
    with caplog.at_level("WARNING"):
        again = LatticeStore(tmp_path).get(BOOM, CONFIG46.collision, POWER_LINE, COARSE)
    assert "unreadable" in caplog.text and "rebuilding" in caplog.text
    np.testing.assert_array_equal(again.free, built.free)
    assert LatticeStore(tmp_path).get(BOOM, CONFIG46.collision, POWER_LINE, COARSE,
                                      cancelled=lambda: True) is not None   # rewritten whole
    with np.load(path) as data:                         # the file of another boom, same name
        foreign = {name: data[name] for name in data.files}
    foreign["key"] = np.array("(1, (9.0, 9.0))")
    np.savez(path, **foreign)
    caplog.clear()
    with caplog.at_level("WARNING"):
        assert LatticeStore(tmp_path).get(BOOM, CONFIG46.collision, POWER_LINE, COARSE,
                                          cancelled=lambda: True) is None   # not taken
    assert "another boom or ground" in caplog.text


def test_steps_and_breadth_first_distances_are_those_of_the_free_grid():
    """A random lattice of three joints (4, 5 and 6 values, 60 % free): each node's steps
    (:meth:`.PlanarLattice.neighbours`, read from :meth:`~.PlanarLattice.movable`) are the free
    nodes one index of one joint away inside the grid, and the distance map is a plain
    breadth-first search's over them."""
    rng = np.random.default_rng(7)
    axes = [np.linspace(0.0, 1.0, n) for n in (4, 5, 6)]
    free = rng.random(4 * 5 * 6) < 0.6
    lattice = PlanarLattice(axes, free.copy())
    shape = (4, 5, 6)

    def grid_steps(node: int) -> list[int]:
        index = np.array(np.unravel_index(node, shape))
        steps = []
        for d in range(3):
            for move in (1, -1):
                other = index.copy()
                other[d] += move
                if 0 <= other[d] < shape[d] and free[np.ravel_multi_index(other, shape)]:
                    steps.append(int(np.ravel_multi_index(other, shape)))
        return sorted(steps)
    for node in range(free.size):
        assert lattice.neighbours(np.array([node])).tolist() == grid_steps(node)
    target = int(np.flatnonzero(free)[0])
    expected = np.full(free.size, -1)
    expected[target], queue = 0, [target]
    for node in queue:
        for other in grid_steps(node):
            if expected[other] < 0:
                expected[other] = expected[node] + 1
                queue.append(other)
    np.testing.assert_array_equal(lattice.distances_to(target), expected)
