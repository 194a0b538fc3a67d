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

"""Search budgets: how much work a plan may spend where, passed in as frozen values.

Every field bounds one loop of the goal-pose search (:mod:`.goal_pose`), the path finder
(:mod:`.path_finder`, :mod:`.path_strategies`) or the lattice (:mod:`.lattice`).  The defaults
are what the benchmark was tuned with; why each value and what else was tried, with the command
that reproduces the measurement, is in ``bench/TUNING.md``.  A test or the benchmark that wants a
smaller search builds its own (``dataclasses.replace(SearchBudget(), restart_seeds=32)``) and
passes it to :class:`.Planner`; nothing patches module constants.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class LatticeBudget:
    """Size of the arm-joint lattice (:mod:`.lattice`) and of a search on it."""

    #: Spacing (deg) of every arm joint: with n arm joints the lattice has ~(range / step)^n nodes.
    step_deg: float = 10.0
    #: Ground clearance (m) a node keeps beyond the obstacle's own, so that the straight legs
    #: between neighbours mostly pass the verification too.
    margin: float = 0.1
    #: Arm 1 elevation (deg) of the hub (the boom stretched, every interior angle 180 deg).
    hub_elevation_deg: float = 80.0
    #: Weight of the distance to the target in the search's order (steps + greed x distance):
    #: 1 is A*, whose chains have the fewest steps; more expands far fewer nodes where the
    #: scene's obstacles make the lattice distance an underestimate, for chains a little
    #: longer (shortcut afterwards anyway).
    greed: int = 2
    #: A search expands one node at a time at first, one more for every this many expanded.
    batch_growth: int = 8
    #: A search expands this many nodes one at a time in plain Python before it goes on in
    #: numpy batches (~15 us an expansion there, ~0.5 ms a numpy round) ...
    single_expansions: int = 256
    #: ... or fewer, once this many of them brought it no nearer the target (a wide search:
    #: its nodes are asked about in large batches, the calls being what costs).
    single_detour: int = 16
    #: Once a search has expanded this many nodes, a batch takes open nodes up to
    #: :attr:`wide_window` beyond the least key (steps + greed x distance) too: a wide search's
    #: least key holds ~3 nodes (a 100 000-node search: 7 500 numpy rounds).
    wide_after: int = 5_000
    wide_window: int = 2
    #: Nodes one step beyond those a search asks about that are classified against the
    #: scene's obstacles in the same numpy call, at most (a call costs ~150 us however few
    #: nodes it holds, ~5 us a node more): the nodes an expansion asks about next are mostly
    #: these.
    lookahead: int = 64
    #: Times a chain is searched again from where a blocked leg began (as many again from the
    #: sources) before the search gives up.
    repairs: int = 24
    #: Slew turns (deg) tried when no chain leaves a configuration at its own slew (after the
    #: other end's slew): the folded boom turned away from what blocks it, unfolded there.  The
    #: small ones last: a boom curled low beside a tank sweeps into it or the truck on a
    #: quarter turn, not on 30 deg (``bench/TUNING.md``).
    turns_deg: tuple[float, ...] = (90.0, -90.0, 180.0, -180.0, 30.0, -30.0)
    #: Nodes a side's search at one slew may classify against the scene's obstacles in a
    #: first pass over its own slew and the turned ones (a goal under a power line at its own
    #: slew: 31 000 nodes, 360 ms; turned a quarter away: 1 600, 24 ms); the searches the limit
    #: stopped run again in a second pass when the first found no chain ...
    first_pass_nodes: int = 3_000
    #: ... and the searches the first pass stopped may classify this many in the second, all
    #: of a side's slews together (on random scenes the second passes that found a chain
    #: classified up to 78 500 nodes, those that found none exhausted 177 000-303 000, 1.1-1.9
    #: s each, up to two a side).
    rerun_nodes: int = 100_000
    #: Nodes a search for the meeting in one plane may classify (:meth:`.LatticePath.
    #: _met_in_plane`, tried where no chain of one side reaches the hub).
    meeting_nodes: int = 20_000
    #: A path on screened legs that fails the verification is searched again on verified legs
    #: when its searches asked about fewer nodes than this, and mended round the legs that fail
    #: when they asked about more (:meth:`.LatticePath.find`).
    mend_after_nodes: int = 10_000
    #: Distance maps to other targets than the hub a lattice keeps (the last asked for; each
    #: ~8 MB, ~0.15 s a breadth-first pass on the five-arm boom).
    kept_maps: int = 2
    #: Lattice configurations at most that a configuration no search leaves even with every
    #: obstacle ignored is followed to, breadth-first by steps on which no two arms cross, to
    #: show its arms wall it in (~50 us a step checked; the walled-in starts of the fresh draws
    #: reach 0-6, the two that are not walled in ~300 000).
    arms_region_nodes: int = 1_000
    #: The fine escape out of a configuration its arms hold (:mod:`.fine_escape`): the step
    #: (deg) of one arm joint, the configurations it expands at most, and how many of them
    #: it asks whether the lattice leaves there (the freed fresh-draw starts: within 5 each).
    escape_step_deg: float = 1.0
    escape_expansions: int = 40
    escape_exits: int = 8
    #: Nodes classified per batch while building (``cancelled`` is polled between batches).
    build_batch: int = 10_000


@dataclass(frozen=True)
class SearchBudget:
    """What one plan may spend on goal poses and paths (defaults: ``bench/TUNING.md``)."""

    #: Damped-least-squares steps that move the whole initial swarm towards the goal.
    seed_projection_steps: int = 4
    #: Every this many particles (and random poses) one points away from the goal ...
    behind_every: int = 4
    #: ... when the goal lies within this share of the folded-back reach.
    behind_reach_share: float = 0.8
    #: Candidates (best personal bests) refined after the swarm, besides the best.
    refined_candidates: int = 3
    #: Random poses refined when no swarm candidate reaches the goal feasibly, and drawn for
    #: other goal poses when no candidate has a path ...
    restart_seeds: int = 256
    #: ... and this many more in the restart when none of those reaches the goal ...
    restart_more_seeds: int = 2048
    #: ... in this many damped-least-squares steps; the best ``refined_candidates`` of them
    #: settle on the goal, then the next as many while none is feasible, up to this many rounds.
    restart_iterations: int = 15
    restart_rounds: int = 4
    #: Other goal configurations tried with a direct leg when no candidate has a path ...
    alternative_candidates: int = 12
    #: ... and the best of them with the staged, hub and lift paths.
    alternative_cheap: int = 4
    #: Goal configurations for which the lattice and the sampling search are tried.
    via_candidates: int = 2
    #: The lattice is tried for the best alternative goal pose at least this far (deg) in slew
    #: from its candidates' when no chain led into those (:meth:`.PathFinder.other_slews`).
    other_slew_deg: float = 30.0
    #: Arm 1 elevations (deg) of the stretched boom when the goal's own elevation does not do.
    hub_elevations_deg: tuple[float, ...] = (45.0, 70.0)
    #: Arm 1 elevations (share of its range) tried for the lift-over path.
    lift_elevations: tuple[float, ...] = (0.6, 0.8, 1.0)
    #: Hub and lift paths screened together (one numpy pass) before their full checks.
    screen_batch: int = 8
    #: Arm crossings of legs taken on the screen's verdict are checked this many
    #: ``check_step`` apart.
    screen_crossing_steps: int = 4
    #: How far (deg) the midpoint of a leg the verification refuses may be moved in one arm
    #: joint for the detour that mends it (:meth:`.PathChecker.mended`), the least first: up
    #: to half a lattice step.
    detour_deg: tuple[float, ...] = (1.0, 2.0, 5.0)
    #: The lattice.
    lattice: LatticeBudget = field(default_factory=LatticeBudget)
