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

"""Collision model of the boom: arm capsules against scene obstacles, and arm against arm.

Two layers, one authority:

* **Swarm layer (numpy).**  The objective (f4, Eq. 12) and the feasibility test of every particle
  need the surface distance from every arm capsule to every obstacle, thousands of times per plan.
  FCL's Python bindings cost microseconds per call, so a particle x arm x obstacle loop would
  dominate a plan.  Here the signed distance of the arm's centre line to an obstacle is computed
  for the whole swarm at once: in closed form for the ground, spheres, boxes and conductors,
  by a grid and two refinement grids for cylinders (the distance to a convex set is convex along
  the arm; a few millimetres of error); a bounding-sphere lower bound skips the pairs too far
  away to matter.
* **Authority (python-fcl).**  Whether a configuration or a trajectory sample keeps its clearances
  is decided by FCL distance queries between ``fcl.Capsule`` arms and the obstacles' FCL shapes
  (boxes, spheres, cylinders, capsules for conductors, a large box for the ground, since FCL's
  half-space distance crashes).  The numpy lower bound only skips FCL calls that cannot change
  the verdict: a pair whose bound already exceeds its clearance.  The queries are unsigned:
  FCL's signed distance runs EPA on touching shapes, and EPA never returns for some degenerate
  contacts (measured: a sphere centred on a capsule's end point, i.e. an obstacle at a joint pin,
  spins forever -- a planner node would hang on that goal).  GJK decides contact and the
  separation; for a pair FCL reports in contact, the penetration depth (which only orders
  infeasible configurations) is the swarm layer's centre-line estimate, capped at zero.

Self-collision (non-adjacent arms) is decided in the boom plane.  A planar centre-line model
stacks folded arms exactly on top of each other, where real booms keep them apart with pin
offsets of a few decimetres, so "distance below 2 x radius" would make the transport pose and
every unfolding from it a collision.  The rule used: two non-adjacent arms collide when their
centre lines *cross* in the boom plane, i.e. one arm lies on both sides of the other within both
lengths, which is what swinging an arm through another means -- unless the two lie within
``collision.stack_angle_deg`` of parallel with a folded joint (interior angle below that angle)
between them.  Such an arm was folded back onto its neighbour and lies in a layer of the folded
stack, where the model's centre lines coincide but the machine's pin offsets keep the layers
apart (it may overlap arms further along the stack, e.g. a 10 m arm 4 folded onto an 8 m arm 3
reaches back over arm 2).  So that the rule has no sliver at the stack angle, a crossing across a
folded joint a little beyond it counts as layered while shallower than ``STACK_LAYER_DEPTH``,
fading to zero at twice the angle (found: arm 4 unfolding from arm 3 while arm 3 stood 10.1 deg
off straight crossed arm 2 by 16 mm for the first 0.1 deg, between two path samples, and not
before or after).  Not at any angle: that admitted starts with a mid-boom arm folded flat at a
shallow crossing, from which every motion deepens it (random paper-boom starts: 99 -> 94.5 %).
A small-angle crossing without a fold in between is a real crossing.
Arms touching end to end do not cross.  ``test_collision`` checks both halves: unfolding from
transport is free, an arm swung through another is caught.
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np

from .config import BoomGeometry, CollisionSettings
from .kinematics import joint_points, planar_points
from .scene import Obstacle, Scene
from .trajectory import arm_levers, check_samples, joint_levers, unit_fractions

#: Half extent of the FCL box that stands in for the ground half-space (m).
GROUND_HALF_EXTENT = 1000.0
#: The refusing pass of :meth:`CollisionModel.verify_legs` (and every coarse screen of a leg,
#: :meth:`CollisionModel.coarsely_refused`) samples this much coarser than the check step (4 m
#: of boom motion at 0.05 m).  It only refuses early, on evidence; what it lets through is
#: verified at the check step.  20 -> 40 -> 80, interleaved on the 550 hard and shipped plans:
#: median ratio 0.966, 0.936, one path different; random seed 11 at 80: 0.928, none different.
COARSE_STEP_FACTOR = 80
#: Coarse verdicts of legs kept per collision model (:meth:`CollisionModel.coarsely_refused`);
#: beyond this many (~6 MB; a hard plan screens ~1 500 distinct legs) they are forgotten.
COARSE_CACHE_LEGS = 20_000
#: Leg verdicts of :meth:`CollisionModel.verify_legs` kept per collision model; beyond this many
#: they are forgotten.
VERIFIED_CACHE_LEGS = 20_000
#: Samples a leg starts with before conservative advancement refines it.
ADVANCE_START_SAMPLES = 9
#: An arm end closer than this (m) to another arm's centre line touches it, it does not cross.
CROSSING_TOLERANCE = 1e-6
#: A crossing this shallow (m) between arms with a folded joint between them, at the stack angle,
#: stays within the stack's layer offset (pin offsets of a few decimetres).
STACK_LAYER_DEPTH = 0.1
#: Obstacle kinds no sphere usefully encloses (a conductor spans the site): the ground's lower
#: bound is its exact distance, a power line's its conductor's from the arm's midpoint
#: (:meth:`CollisionModel.lower_bounds`).
UNBOUNDED_KINDS = ("ground", "power_line")
#: Grid sizes of the three-level minimisation along an arm (first grid, then two zooms).
GRID = (17, 9, 9)


def arm_segments(boom: BoomGeometry, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end points of every arm: two arrays ``(..., n_arms, 3)``."""
    points = joint_points(boom, q)
    return points[..., :-1, :], points[..., 1:, :]


def signed_distance(obstacle: Obstacle, points: np.ndarray) -> np.ndarray:
    """Signed distance (m, negative inside) from ``points (..., 3)`` to ``obstacle``'s surface."""
    if obstacle.kind == "ground":
        return points[..., 2] - obstacle.z
    if obstacle.kind == "sphere":
        return np.linalg.norm(points - obstacle.position, axis=-1) - obstacle.radius
    if obstacle.kind == "power_line":
        axis = obstacle.end - obstacle.start
        t = np.clip(((points - obstacle.start) @ axis) / (axis @ axis), 0.0, 1.0)
        nearest = obstacle.start + t[..., None] * axis
        return np.linalg.norm(points - nearest, axis=-1) - obstacle.radius
    local = (points - obstacle.position) @ obstacle.rotation
    if obstacle.kind == "box":
        excess = np.abs(local) - obstacle.size / 2.0
    else:  # cylinder, axis = local z
        excess = np.stack((np.hypot(local[..., 0], local[..., 1]) - obstacle.radius,
                           np.abs(local[..., 2]) - obstacle.length / 2.0), axis=-1)
    outside = np.linalg.norm(np.maximum(excess, 0.0), axis=-1)
    inside = np.minimum(excess.max(axis=-1), 0.0)
    return outside + inside


def segment_distance(obstacle: Obstacle, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Smallest signed distance from the segments ``start -> end`` (``(M, 3)``) to the obstacle.

    Exact for the ground (linear: the lower end), spheres and conductors (:func:`segment_gap`)
    and boxes (:func:`box_segment_distance`).  For a cylinder the signed distance to a convex set
    is convex along a line, so the minimum lies in the bracket around the best grid point; two
    zooms bring the error to well under a centimetre on a 10 m arm.
    """
    if obstacle.kind == "ground":
        return np.minimum(start[:, 2], end[:, 2]) - obstacle.z
    if obstacle.kind == "power_line":
        return segment_gap(start, end, obstacle.start, obstacle.end) - obstacle.radius
    if obstacle.kind == "sphere":
        return point_segment_gap(obstacle.position, start, end) - obstacle.radius
    if obstacle.kind == "box":
        return box_segment_distance((start - obstacle.position) @ obstacle.rotation,
                                    (end - start) @ obstacle.rotation, obstacle.size / 2.0)
    direction = end - start
    lo = np.zeros(start.shape[0])
    width = np.ones(start.shape[0])
    best = None
    for level, n in enumerate(GRID):
        t = lo[:, None] + width[:, None] * np.linspace(0.0, 1.0, n)
        d = signed_distance(obstacle, start[:, None, :] + t[..., None] * direction[:, None, :])
        k = d.argmin(axis=1)
        best = d[np.arange(d.shape[0]), k]
        if level + 1 < len(GRID):
            step = width / (n - 1)
            lo = (t[np.arange(t.shape[0]), k] - step).clip(0.0, 1.0)
            width = np.minimum(2.0 * step, 1.0 - lo)
    return best


def point_segment_gap(point: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Exact distance from one ``point`` to the segments ``start -> end`` (``(M, 3)``)."""
    direction = end - start
    length2 = np.maximum((direction * direction).sum(axis=-1), 1e-12)
    t = (((point - start) * direction).sum(axis=-1) / length2).clip(0.0, 1.0)
    gap = start + t[:, None] * direction - point
    return np.sqrt((gap * gap).sum(axis=-1))


def box_segment_distance(start: np.ndarray, direction: np.ndarray,
                         half: np.ndarray) -> np.ndarray:
    """Exact smallest signed distance from segments to an axis-aligned box about the origin.

    ``start`` and ``direction`` (``(M, 3)``) are the segments in the box's frame, ``half`` its
    half extents (``(3,)`` or ``(M, 3)``).  The signed distance is convex along a segment; its
    minimum lies at one of a few candidate points, and the smallest value at them is exact:

    * outside the box the squared distance is a sum of squares over the axes the point lies
      beyond; that set (and the side) only changes where the segment crosses a face plane, so
      between consecutive crossings (at most six) it is one quadratic.  Its derivative does not
      decrease along the segment, so the minimum lies in the stretch where the derivative at
      the crossings turns non-negative, minimised there in closed form (one stretch per
      segment: half the time of minimising all seven and taking the least);
    * inside (only for the segments that reach the box), the distance is the largest of six
      linear functions (``+-x_i - h_i``), whose minimum is at an end or where two of them meet.

    Coordinates run along the first axis (``(3, M)``, ``(3, breaks, M)``) so that sums over them
    are plain adds (:func:`_coordinate_sum`).
    """
    s, d = np.ascontiguousarray(start.T), np.ascontiguousarray(direction.T)  # (strided: 2x)
    h = np.ascontiguousarray(np.broadcast_to(half, start.shape).T)
    m = start.shape[0]
    breaks = np.zeros((8, m))                  # 0, the six face-plane crossings, 1; sorted
    breaks[7] = 1.0
    moving = d != 0.0                          # (a segment parallel to a face never crosses it)
    with np.errstate(over="ignore"):
        np.divide(h - s, d, out=breaks[1:4], where=moving)
        np.divide(-h - s, d, out=breaks[4:7], where=moving)
    breaks[1:7].clip(0.0, 1.0, out=breaks[1:7])   # (an overflow to +-inf: a far crossing)
    breaks.sort(axis=0)
    x = s[:, None, :] + breaks[None] * d[:, None, :]
    beyond = np.maximum(np.abs(x) - h[:, None, :], 0.0)
    rising = _coordinate_sum(np.copysign(beyond, x) * d[:, None, :]) >= 0.0   # (8, M)
    rising[-1] = True                          # (still falling at the end: the minimum is there)
    k = np.argmax(rising, axis=0)
    columns = np.arange(m)
    lo, hi = breaks[np.maximum(k - 1, 0), columns], breaks[k, columns]
    middle = s + (lo + hi) / 2.0 * d
    slope = np.where(np.abs(middle) > h, d, 0.0)
    numerator = -_coordinate_sum((s - np.copysign(h, middle)) * slope)
    denominator = _coordinate_sum(slope * slope)
    t = np.divide(numerator, denominator, out=lo.copy(), where=denominator > 0.0).clip(lo, hi)
    distance = _box_signed(s, d, h, t)
    reach = np.flatnonzero(distance < 1e-9)          # on the surface, give or take rounding
    if reach.size:
        s, d, h = s[:, reach], d[:, reach], h[:, reach]
        offset = np.concatenate((s - h, -s - h))     # the face functions: offset + rate t
        rate = np.concatenate((d, -d))
        j, k = _FACE_PAIRS
        gap = rate[k] - rate[j]
        candidates = np.zeros((len(j) + 2, reach.size))   # where two meet, then both ends
        candidates[-1] = 1.0
        np.divide(offset[j] - offset[k], gap, out=candidates[:-2], where=gap != 0.0)
        candidates[:-2].clip(0.0, 1.0, out=candidates[:-2])
        inside = _box_signed(s[:, None], d[:, None], h[:, None], candidates).min(axis=0)
        distance[reach] = np.minimum(distance[reach], inside)
    return distance


#: The 15 pairs of a box's six face functions (``+-x_i - h_i``), for where two of them meet.
_FACE_PAIRS = np.triu_indices(6, 1)


def _box_signed(s: np.ndarray, d: np.ndarray, h: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Signed box distance at ``s + t d``; ``s``, ``d``, ``h`` hold the coordinates along their
    first axis and broadcast against ``t`` over the rest (``(3, M)`` and ``(M,)``, or ``(3, 1,
    M)`` and ``(K, M)``)."""
    excess = np.abs(s + t * d) - h
    beyond = np.maximum(excess, 0.0)
    return (np.sqrt(_coordinate_sum(beyond * beyond))
            + np.minimum(np.maximum(np.maximum(excess[0], excess[1]), excess[2]), 0.0))


def _coordinate_sum(a: np.ndarray) -> np.ndarray:
    """``a.sum(axis=0)`` for three coordinates, as two adds (a reduction costs more here)."""
    return a[0] + a[1] + a[2]


def segment_gap(start: np.ndarray, end: np.ndarray, other_start: np.ndarray,
                other_end: np.ndarray) -> np.ndarray:
    """Exact distance between the segments ``start -> end`` (``(M, 3)``) and one other segment.

    The closest points of two segments (Ericson, *Real-Time Collision Detection*, 5.1.9),
    vectorised: the unconstrained pair of parameters, clamped to the other segment, then the
    first one recomputed and clamped.  Both segments have length (arms, conductors).
    """
    d1 = end - start
    d2 = other_end - other_start
    r = start - other_start
    a = (d1 * d1).sum(axis=-1)
    e = float(d2 @ d2)
    f = r @ d2
    c = (d1 * r).sum(axis=-1)
    b = d1 @ d2
    denominator = a * e - b * b
    parallel = denominator <= 1e-12 * a * e
    s = np.where(parallel, 0.0, ((b * f - c * e) / np.where(parallel, 1.0, denominator)
                                 ).clip(0.0, 1.0))
    t = (b * s + f) / e
    s = np.where(t < 0.0, (-c / a).clip(0.0, 1.0),
                 np.where(t > 1.0, ((b - c) / a).clip(0.0, 1.0), s))
    t = t.clip(0.0, 1.0)
    gap = start + s[:, None] * d1 - (other_start + t[:, None] * d2)
    return np.sqrt((gap * gap).sum(axis=-1))


@dataclass(frozen=True)
class Verification:
    """Outcome of checking configurations (usually trajectory samples) with FCL."""

    collision_free: bool
    min_clearance: float | None       # smallest arm-obstacle surface distance seen (m)
    first_violation: int | None       # index of the first sample that breaks a clearance
    reason: str                       # empty when collision-free


@dataclass(frozen=True)
class LegVerdict:
    """One straight leg's obstacle verdict in :meth:`CollisionModel.verify_legs`: it depends on
    nothing but the leg's ends and the check step, so a leg that many candidate paths share
    (a shortcut's legs, then the shortcut path; a screened shortcut that failed, then the
    verified one) is advanced once."""

    smallest: float                   # smallest arm-obstacle distance measured on it (m)
    violation: int | None             # its first sample inside a clearance, None when clear
    reason: str                       # empty when clear


@dataclass(frozen=True)
class _EnclosingSpheres:
    """Spheres enclosing some of a scene's obstacles: lower bounds of an arm's distance to them
    in one matrix product (:meth:`gaps`)."""

    columns: np.ndarray         # the obstacles' indices in the scene
    centres_t: np.ndarray       # (3, S): the centres as columns
    centres_sq: np.ndarray      # (S,): their squared norms
    reach: np.ndarray           # (S,): each sphere's radius plus the arm's
    encloses_boxes: bool

    @classmethod
    def around(cls, scene: Scene, columns: list[int], link_radius: float) -> _EnclosingSpheres:
        """The enclosing spheres of the scene's obstacles ``columns`` (none: an empty set)."""
        obstacles = [scene.obstacles[k] for k in columns]
        centres_t = np.array([o.position for o in obstacles]).reshape(-1, 3).T.copy()
        return cls(np.array(columns, dtype=int), centres_t, (centres_t ** 2).sum(axis=0),
                   np.array([o.bounding_radius for o in obstacles]) + link_radius,
                   any(o.kind == "box" for o in obstacles))

    def gaps(self, start: np.ndarray, end: np.ndarray) -> np.ndarray:
        """Distance from the segments ``start -> end`` (``(M, 3)``) to each sphere's surface less
        the arm's radius, ``(M, S)``.

        ``|s + t d - c|^2 = |s - c|^2 - t (2 (c - s).d - t |d|^2)`` with ``t`` the clamped
        projection (the squares of a site's coordinates, < 1e4 m^2, round to ~1e-12 m^2: the
        square root is off by 2e-6 m at most where the segment passes through a centre, where
        the bound is deep below zero, and by ~1e-12 m where it grazes a sphere).
        """
        direction = end - start
        to_centre = direction @ self.centres_t - np.einsum("ij,ij->i", start,
                                                           direction)[:, None]
        length2 = np.maximum(np.einsum("ij,ij->i", direction, direction), 1e-12)[:, None]
        t = (to_centre / length2).clip(0.0, 1.0)
        square = (np.einsum("ij,ij->i", start, start)[:, None]
                  - 2.0 * (start @ self.centres_t) + self.centres_sq
                  - t * (2.0 * to_centre - t * length2))
        return np.sqrt(np.maximum(square, 0.0)) - self.reach


class CollisionModel:
    """Distances and verdicts for one boom in one scene."""

    def __init__(self, boom: BoomGeometry, scene: Scene, settings: CollisionSettings) -> None:
        self.boom = boom
        self.scene = scene
        self.settings = settings
        self.clearances = np.array([o.clearance for o in scene.obstacles], dtype=float)
        kinds = [o.kind for o in scene.obstacles]
        # Enclosing spheres of the obstacles that have one, for :meth:`lower_bounds`; those of all
        # but the boxes for :meth:`obstacle_distances`, which measures the boxes within its
        # horizon exactly: there a box's sphere only spares some exact distances, and costs
        # more than it spares (the tail plans of a fresh draw: 18 % more exact box distances,
        # a fifth less time in obstacle_distances).
        bounded = [k for k, kind in enumerate(kinds) if kind not in UNBOUNDED_KINDS]
        self._enclosing = _EnclosingSpheres.around(scene, bounded, boom.link_radius)
        self._enclosing_unboxed = _EnclosingSpheres.around(
            scene, [k for k in bounded if kinds[k] != "box"], boom.link_radius)
        self._grounds = np.array([k for k, kind in enumerate(kinds) if kind == "ground"],
                                 dtype=int)
        self._ground_levels = np.array([scene.obstacles[k].z for k in self._grounds]
                                       ) + boom.link_radius
        self._lines = [k for k, kind in enumerate(kinds) if kind == "power_line"]
        # Each conductor's start, direction and its squared length, for :meth:`_line_bounds`.
        self._conductors = [(scene.obstacles[k].start, scene.obstacles[k].end
                             - scene.obstacles[k].start,
                             float(np.sum((scene.obstacles[k].end
                                           - scene.obstacles[k].start) ** 2)))
                            for k in self._lines]
        # Obstacles whose bound is not already their distance (a sphere's enclosing sphere is
        # itself, the unbounded kinds get theirs exactly) and are no box (boxes go in a batch).
        self._refined = [k for k, kind in enumerate(kinds)
                         if kind not in UNBOUNDED_KINDS + ("sphere", "box")]
        # Boxes stacked (indices, rotations side by side, centres and half extents in their own
        # frames), so that their bounds and distances go in one numpy pass however many a scene
        # has.
        boxes = [o for o in scene.obstacles if o.kind == "box"]
        self._boxes = np.array([k for k, o in enumerate(scene.obstacles) if o.kind == "box"],
                               dtype=int)
        self._box_frames = (np.hstack([o.rotation for o in boxes]) if boxes
                            else np.zeros((3, 0)))
        self._box_origins = np.array([o.position @ o.rotation for o in boxes]).reshape(-1, 3)
        self._box_halves = np.array([o.size / 2.0 for o in boxes]).reshape(-1, 3)
        self._fcl_obstacles = [fcl.CollisionObject(*_fcl_geometry(o)) for o in scene.obstacles]
        self._fcl_arms = [fcl.CollisionObject(fcl.Capsule(boom.link_radius, float(length)))
                          for length in boom.arm_lengths]
        self._request = fcl.DistanceRequest(enable_signed_distance=False)  # see module doc
        self._coarse_verdicts: dict[tuple[bytes, bytes, float], bool] = {}
        # Legs of paths verified clear with ``pin`` (:meth:`verify_legs`): their verdicts;
        # coarse verdicts pinned by :meth:`pin_screened`.  :meth:`forget` keeps both.
        self._pinned: dict[tuple[bytes, bytes, float], LegVerdict] = {}
        # Legs verified since :meth:`forget` (:meth:`verify_legs`): each one's verdict.
        self._verified: dict[tuple[bytes, bytes, float], LegVerdict] = {}
        self._pinned_coarse: dict[tuple[bytes, bytes, float], bool] = {}
        # The boom-motion metric's levers (:func:`.joint_levers`, as :func:`.check_samples`
        # counts a leg's samples), the same without the slew's (:meth:`plane_samples`), and
        # each arm's own (:meth:`_advance`).
        self._joint_levers = joint_levers(boom)
        self._plane_levers = np.concatenate(([0.0], self._joint_levers[1:]))
        self._arm_levers = arm_levers(boom)
        n = boom.n_arms
        self._pairs = np.array([(i, j) for i in range(n) for j in range(i + 2, n)],
                               dtype=int).reshape(-1, 2)
        self._stack_angle = np.deg2rad(settings.stack_angle_deg)
        self._stack_sine = np.sin(self._stack_angle)
        # Joint indices (into q) between arm i and arm j: theta of joints i+2 .. j+1.
        self._between = np.zeros((len(self._pairs), boom.n_joints))
        for k, (i, j) in enumerate(self._pairs):
            self._between[k, i + 2:j + 2] = 1.0
        self._pair_lengths = (np.asarray(boom.arm_lengths, dtype=float)[self._pairs[:, 0]],
                              np.asarray(boom.arm_lengths, dtype=float)[self._pairs[:, 1]])

    @property
    def has_obstacles(self) -> bool:
        return len(self.scene) > 0

    # ---- swarm layer -------------------------------------------------------------------------
    def lower_bounds(self, start: np.ndarray, end: np.ndarray) -> np.ndarray:
        """Cheap lower bounds of arm-obstacle surface distances, ``(M, n_obstacles)``.

        Distance from the arm segment to a sphere enclosing the obstacle, less both radii; for a
        box the larger of that and the gap between the box and the segment's bounding box in the
        box's frame (a building's enclosing sphere holds half the site).  The ground
        (:data:`UNBOUNDED_KINDS`) gets its exact distance, and so do spheres (their enclosing
        sphere is themselves); a power line (no useful enclosing sphere: a conductor spans the
        site) the distance from the arm's midpoint to the conductor less half the arm
        (:meth:`_line_bounds`), its exact distance being left to the callers that need it.
        The segment-to-centre distances of all enclosing spheres come from one matrix product
        (:meth:`_EnclosingSpheres.gaps`).
        """
        return self._bounds(start, end, self._in_box_frames(start, end), self._enclosing)

    def _in_box_frames(self, start: np.ndarray, end: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray] | None:
        """The segments' ends in every box's frame, two ``(M, boxes, 3)`` (None: no box)."""
        if not self._boxes.size:
            return None
        shape = (start.shape[0], self._boxes.size, 3)
        return ((start @ self._box_frames).reshape(shape) - self._box_origins,
                (end @ self._box_frames).reshape(shape) - self._box_origins)

    def _bounds(self, start: np.ndarray, end: np.ndarray,
                box_frames: tuple[np.ndarray, np.ndarray] | None,
                spheres: _EnclosingSpheres) -> np.ndarray:
        """:meth:`lower_bounds` from the segments' ends in the box frames (:meth:`_in_box_frames`,
        which :meth:`obstacle_distances` reuses) and the enclosing ``spheres`` of some obstacles;
        a box without one is bounded by its gap to the segment's bounding box alone."""
        bounds = np.empty((start.shape[0], len(self.scene.obstacles)))
        if spheres.columns.size:
            bounds[:, spheres.columns] = spheres.gaps(start, end)
        if self._grounds.size:
            bounds[:, self._grounds] = (np.minimum(start[:, 2], end[:, 2])[:, None]
                                        - self._ground_levels)
        if self._lines:
            bounds[:, self._lines] = self._line_bounds(start, end)
        if self._boxes.size:
            a, b = box_frames
            apart = np.maximum(np.maximum(np.minimum(a, b) - self._box_halves,
                                          -self._box_halves - np.maximum(a, b)), 0.0)
            gap = np.sqrt(np.einsum("mbi,mbi->mb", apart, apart)) - self.boom.link_radius
            bounds[:, self._boxes] = (np.maximum(bounds[:, self._boxes], gap)
                                      if spheres.encloses_boxes else gap)
        return bounds

    def _line_bounds(self, start: np.ndarray, end: np.ndarray) -> np.ndarray:
        """Lower bounds of the arms' (``start -> end``, ``(M, 3)``) surface distances to each
        power line, ``(M, lines)``: the distance from the arm's midpoint to the conductor less
        half the arm, the conductor's radius and the arm's (every point of the arm lies within
        half its length of the midpoint).  A third of the exact :func:`segment_gap`'s cost; the
        exact distance is needed only within a clearance and a horizon (the lattice's nodes
        under a line: most arms keep metres beyond it)."""
        middle = (start + end) / 2.0
        half = np.sqrt(np.einsum("ij,ij->i", end - start, end - start)) / 2.0
        bounds = np.empty((start.shape[0], len(self._lines)))
        for column, (k, (origin, direction, length2)) in enumerate(zip(self._lines,
                                                                       self._conductors)):
            offset = middle - origin
            t = (offset @ direction / length2).clip(0.0, 1.0)
            gap = offset - t[:, None] * direction
            bounds[:, column] = (np.sqrt(np.einsum("ij,ij->i", gap, gap)) - half
                                 - self.scene.obstacles[k].radius - self.boom.link_radius)
        return bounds

    def _refine_lines(self, distance: np.ndarray, start: np.ndarray, end: np.ndarray,
                      limit: np.ndarray) -> None:
        """Replace, in place, the power lines' bounds in ``distance`` (``(M, n_obstacles)``,
        :meth:`lower_bounds`) below ``limit`` (per obstacle) by their exact distance."""
        for k in self._lines:
            rows = np.flatnonzero(distance[:, k] < limit[k])
            if rows.size:
                distance[rows, k] = (segment_distance(self.scene.obstacles[k], start[rows],
                                                      end[rows]) - self.boom.link_radius)

    def obstacle_distances(self, q: np.ndarray, horizon: float | None = None,
                           points: np.ndarray | None = None) -> np.ndarray:
        """Surface distance from the boom to each obstacle, ``(N, n_obstacles)`` (numpy layer):
        the least of its arms' (:meth:`segment_distances`, with ``horizon``).  ``points``: the
        joint points of ``q`` (:func:`.joint_points`) when the caller has them already.
        """
        q = np.atleast_2d(q)
        n, n_arms = q.shape[0], self.boom.n_arms
        if not self.has_obstacles or n == 0:
            return np.zeros((n, len(self.scene.obstacles)))
        points = joint_points(self.boom, q) if points is None else points
        distance = self.segment_distances(points[:, :-1, :].reshape(-1, 3),
                                          points[:, 1:, :].reshape(-1, 3), horizon)
        return distance.reshape(n, n_arms, -1).min(axis=1)

    def segment_distances(self, start: np.ndarray, end: np.ndarray,
                          horizon: float | None = None) -> np.ndarray:
        """Surface distance from each arm ``start -> end`` (``(M, 3)``, the arm's radius
        included) to each obstacle, ``(M, n_obstacles)``.

        Pairs whose lower bound is beyond ``clearance + horizon`` (default
        :attr:`.CollisionSettings.influence_distance`) keep the bound (it is all the objective
        needs there); the rest get :func:`segment_distance` (spheres and the ground have theirs
        already, :meth:`lower_bounds`).
        """
        horizon = self.settings.influence_distance if horizon is None else horizon
        box_frames = self._in_box_frames(start, end)
        distance = self._bounds(start, end, box_frames, self._enclosing_unboxed)
        limit = self.clearances + horizon
        self._refine_lines(distance, start, end, limit)
        for k in self._refined:
            rows = np.flatnonzero(distance[:, k] < limit[k])
            if rows.size:
                distance[rows, k] = (segment_distance(self.scene.obstacles[k], start[rows],
                                                      end[rows]) - self.boom.link_radius)
        if self._boxes.size:
            rows, box = np.nonzero(distance[:, self._boxes] < limit[self._boxes])
            if rows.size:                        # every box's near arms in one call
                local = box_frames[0][rows, box]
                along = box_frames[1][rows, box] - local
                distance[rows, self._boxes[box]] = (
                    box_segment_distance(local, along, self._box_halves[box])
                    - self.boom.link_radius)
        return distance

    def arm_pairs(self) -> np.ndarray:
        """The non-adjacent arm pairs ``(i, j)``, ``i + 2 <= j``, that can cross, ``(P, 2)``."""
        return self._pairs

    def self_collisions(self, q: np.ndarray) -> np.ndarray:
        """True where two non-adjacent arms cross in the boom plane, ``(N,)``."""
        return self.crossing_depth(q) > 0.0

    def crossing_depth(self, q: np.ndarray, strict: bool = False,
                       planar: np.ndarray | None = None,
                       pairs: np.ndarray | None = None,
                       layer_tolerance: bool = True) -> np.ndarray:
        """How deep non-adjacent arms cross in the boom plane (m, summed over pairs), ``(N,)``.

        For each pair, the *straddle* of an arm is how far its ends reach across the other arm's
        centre line on the side it reaches least (negative: how far it stays short of crossing).
        Two arms cross when both straddle; the depth is the smaller straddle, the distance an arm
        end would have to move to undo it, graded so that the swarm can climb out of a crossing.

        The default is the path rule of the module docstring (folded stacks pass).  ``strict``
        is the rule for goal configurations: arms in a folded stack count, and so does coming
        within ``collision.self_clearance`` of a crossing, so that a goal never sits folded or on
        the edge of a crossing, from where nearly every motion would cross.  ``planar``: the
        planar points of ``q`` (:func:`.planar_points`) when the caller has them already.
        ``pairs``: only these pairs of :meth:`arm_pairs` (indices), e.g. those a partial
        configuration already fixes (:func:`.lattice.build_lattice`).  ``layer_tolerance``
        False: of the stack's exemption only arms within the stack angle of parallel pass, no
        shallow crossing across a fold does (how much a configuration leans on that tolerance,
        :mod:`.fine_escape`).
        """
        q = np.atleast_2d(q)
        chosen, (len_u, len_v), between = self._pairs, self._pair_lengths, self._between
        if pairs is not None:
            chosen, between = chosen[pairs], between[pairs]
            len_u, len_v = len_u[pairs], len_v[pairs]
        if not len(chosen):
            return np.zeros(q.shape[0])
        points = planar_points(self.boom, q) if planar is None else planar
        x, z = points[..., 0], points[..., 1]                   # (N, n_arms + 1) each
        i, j = chosen[:, 0], chosen[:, 1]                       # arm i's ends: points i, i + 1
        ax0, az0, bx0, bz0 = x[:, i], z[:, i], x[:, j], z[:, j]
        ux, uz = x[:, i + 1] - ax0, z[:, i + 1] - az0           # the arms as vectors, (N, pairs)
        vx, vz = x[:, j + 1] - bx0, z[:, j + 1] - bz0
        # Signed distances (m) of each arm's ends from the other arm's centre line (2-D cross
        # products, component by component: ~2x faster than on stacked (N, pairs, 2) arrays).
        dx, dz = ax0 - bx0, az0 - bz0
        a_side0 = (vx * dz - vz * dx) / len_v
        a_side1 = (vx * (dz + uz) - vz * (dx + ux)) / len_v
        b_side0 = (uz * dx - ux * dz) / len_u
        b_side1 = (ux * (vz - dz) - uz * (vx - dx)) / len_u
        straddle_a = np.minimum(np.maximum(a_side0, a_side1), -np.minimum(a_side0, a_side1))
        straddle_b = np.minimum(np.maximum(b_side0, b_side1), -np.minimum(b_side0, b_side1))
        margin = self.settings.self_clearance if strict else -CROSSING_TOLERANCE
        depth = np.minimum(straddle_a, straddle_b) + margin
        if not strict:
            # The stack's exemption, for the pairs that cross only: most samples of a path
            # cross nowhere (a third of this function's time on a path's samples).
            rows, k = np.nonzero(depth > 0.0)
            if rows.size:
                folded = q[rows] < self._stack_angle                     # (crossings, joints)
                fold_between = (folded * between[k]).sum(axis=1) > 0.0
                sine = (np.abs(ux[rows, k] * vz[rows, k] - uz[rows, k] * vx[rows, k])
                        / (len_u[k] * len_v[k]))
                parallel = sine < self._stack_sine
                # Beyond the stack angle the tolerated depth fades from STACK_LAYER_DEPTH to
                # zero at twice the angle, so the rule has no sliver at the threshold.
                fade = (2.0 - np.arcsin(np.minimum(sine, 1.0)) / self._stack_angle
                        ).clip(0.0, 1.0)
                crossing = depth[rows, k]
                tolerated = STACK_LAYER_DEPTH if layer_tolerance else 0.0
                layered = parallel | (crossing < tolerated * fade)
                depth[rows, k] = np.where(layered & fold_between, 0.0, crossing)
        return np.maximum(depth, 0.0).sum(axis=1)

    def point_distances(self, point: np.ndarray) -> np.ndarray:
        """Signed distance from one point (the goal) to each obstacle's surface, ``(n_obs,)``."""
        return np.array([float(signed_distance(o, np.asarray(point, dtype=float)))
                         for o in self.scene.obstacles])

    # ---- authority ---------------------------------------------------------------------------
    def fcl_distances(self, q: np.ndarray, margin: float = 0.5) -> np.ndarray:
        """FCL surface distances, boom to each obstacle, ``(N, n_obstacles)``, negative in contact.

        Pairs whose numpy lower bound exceeds ``clearance + margin`` cannot break their clearance
        and keep the bound; every other arm-obstacle pair is measured by FCL.  Where FCL finds
        contact, the (negative) depth is the centre-line estimate of ``segment_distance`` (see
        the module docstring for why not FCL's signed distance).
        """
        q = np.atleast_2d(q)
        if not self.has_obstacles:
            return np.zeros((q.shape[0], 0))
        return self._arm_fcl_distances(q, margin).min(axis=1)

    def _arm_fcl_distances(self, q: np.ndarray, margin: float = 0.5,
                           wanted: np.ndarray | None = None) -> np.ndarray:
        """:meth:`fcl_distances` per arm, ``(N, n_arms, n_obstacles)``; ``wanted`` (bool, that
        shape): only those pairs are measured by FCL, the others keep their numpy lower
        bound."""
        n, n_arms = q.shape[0], self.boom.n_arms
        start, end = arm_segments(self.boom, q)
        flat = self.lower_bounds(start.reshape(-1, 3), end.reshape(-1, 3))
        self._refine_lines(flat, start.reshape(-1, 3), end.reshape(-1, 3),
                           self.clearances + margin)
        bounds = flat.reshape(n, n_arms, -1)
        rotations = _arm_rotations(start, end)
        centres = (start + end) / 2.0
        near = bounds < self.clearances + margin
        todo = np.argwhere(near if wanted is None else near & wanted)
        contacts = np.zeros(len(todo), dtype=bool)
        for row, (i, a, k) in enumerate(todo):
            arm = self._fcl_arms[a]
            arm.setTransform(fcl.Transform(rotations[i, a], centres[i, a]))
            result = fcl.DistanceResult()
            bounds[i, a, k] = fcl.distance(arm, self._fcl_obstacles[k], self._request, result)
            contacts[row] = bounds[i, a, k] <= 0.0
        for k in np.unique(todo[contacts, 2]):      # depths of contacts, one batch per obstacle
            i, a = todo[contacts & (todo[:, 2] == k)][:, :2].T
            depth = segment_distance(self.scene.obstacles[k], start[i, a], end[i, a])
            bounds[i, a, k] = np.minimum(depth - self.boom.link_radius, 0.0)
        return bounds

    def verify_legs(self, waypoints: np.ndarray, check_step: float,
                    pin: bool = False) -> Verification:
        """Check the straight joint-space legs through ``waypoints`` as a whole path.

        ``pin``: when the path is clear, keep its legs as verified (their smallest distance,
        beyond :meth:`forget`), so that later paths through them check only their other legs:
        the warm-up's prepared chain out of the transport pose, the first legs of every plan
        from there (its verification took 18-29 ms of each such plan on the
        hard scenes).  A pinned leg gets the same checks at the same samples as any other once,
        and a leg's verdict depends on nothing but its ends and ``check_step``.  So every leg
        verified on FCL's word is kept (:class:`LegVerdict`, until :meth:`forget`): a shortcut
        verifies legs, then the path of them, and a screened shortcut that fails its
        verification is shortcut again on verified legs, mostly through the same ones.  On
        random seed 16's 54 plans over 100 ms, 2 206 -> 1 773 legs advanced, their
        verification 5.5-7.2 -> 4.4-5.2 s, every path the same.

        Most candidate paths (staged, hub, lift) are refused, many over long sweeps; a numpy
        pass at :data:`COARSE_STEP_FACTOR` times the step refuses those first (a violation at a
        coarse sample is one of the path; ``first_violation`` then indexes the coarse samples,
        in-plane then boom-motion ones, leg after leg, and the reason is the first refused
        leg's).
        Arm crossings are checked at samples no more than ``check_step`` of the arms' motion in
        the boom plane apart (:meth:`plane_samples`: the slew moves nothing a crossing depends
        on, and a slewing leg needs dozens of times fewer).
        Obstacles by conservative advancement on FCL distances: no point of an arm moves further
        than the leg's motion metric of that arm (:func:`.trajectory.arm_levers`), so where an
        arm's slack (distance less clearance) to an obstacle is ``s`` it keeps that clearance
        within ``s`` of its motion; a stretch between two samples is proven clear when every arm
        and obstacle's slacks at its ends cover it, or when it is no longer than ``check_step``
        of boom motion; other stretches are halved until one of the two holds
        (:meth:`_advance`).  Far from obstacles a leg needs a handful of FCL-checked samples where
        fixed steps needed thousands (a 46 m boom slewing half a turn moves ~150 m); close to
        one the samples are as dense as before.  ``first_violation`` indexes the samples of
        :func:`.trajectory.check_samples` at ``check_step`` (of :meth:`plane_samples` for a
        crossing), leg after leg.
        """
        legs = list(zip(waypoints[:-1], waypoints[1:]))
        if self.coarsely_refused([waypoints], check_step)[0]:   # on numpy evidence (see verify)
            coarse, offset = check_step * COARSE_STEP_FACTOR, 0
            for a, b in legs:         # the verdict of the first refused leg, from its samples
                samples = np.vstack((self.plane_samples(a, b, coarse),
                                     check_samples(self.boom, a, b, coarse)))
                if self._coarse_verdicts[(a.tobytes(), b.tobytes(), coarse)]:
                    found = self.verify(samples)
                    return Verification(False, found.min_clearance,
                                        offset + (found.first_violation or 0), found.reason)
                offset += len(samples)
        keys = [(a.tobytes(), b.tobytes(), check_step) for a, b in legs]
        if len(self._verified) > VERIFIED_CACHE_LEGS:
            self._verified.clear()
        known = [self._pinned.get(key) or self._verified.get(key) for key in keys]
        blocks = [self.plane_samples(a, b, check_step) for a, b in legs]
        todo = [k for k, verdict in enumerate(known) if verdict is None]
        if todo:
            crossing = self.self_collisions(np.vstack([blocks[k] for k in todo]))
            if crossing.any():                    # index among all legs' samples
                first = int(np.argmax(crossing))
                ends = np.cumsum([len(blocks[k]) for k in todo])
                j = int(np.searchsorted(ends, first, side="right"))
                index = (sum(len(block) for block in blocks[:todo[j]]) + first
                         - (int(ends[j - 1]) if j else 0))
                return Verification(False, None, index, "two arms cross each other")
        if not self.has_obstacles:
            return Verification(True, None, None, "")
        min_clearance, offset = np.inf, 0
        for k, ((a, b), key) in enumerate(zip(legs, keys)):
            travel = float(np.abs(b - a) @ self._joint_levers)
            count = max(2, int(np.ceil(travel / check_step)) + 1)
            verdict = known[k]
            if verdict is None:
                verdict = known[k] = self._verified[key] = self._leg_verdict(
                    a, b, travel, check_step, count)
            min_clearance = min(min_clearance, verdict.smallest)
            if verdict.violation is not None:
                return Verification(False, min_clearance, offset + verdict.violation,
                                    verdict.reason)
            offset += count
        if pin:
            self._pinned.update(zip(keys, known))
        return Verification(True, min_clearance, None, "")

    def _leg_verdict(self, a: np.ndarray, b: np.ndarray, travel: float, check_step: float,
                     count: int) -> LegVerdict:
        """One leg's obstacle verdict by conservative advancement (:meth:`_advance`); its
        violation indexed among the leg's ``count`` samples at ``check_step``."""
        fractions, distances = self._advance(a, b, travel, check_step)
        slack = (distances - self.clearances).min(axis=1)
        smallest = float(distances.min())
        if not (slack < 0.0).any():
            return LegVerdict(smallest, None, "")
        first = int(np.argmax(slack < 0.0))
        k = int(np.argmin(distances[first] - self.clearances))
        obstacle = self.scene.obstacles[k]
        return LegVerdict(smallest, int(round(fractions[first] * (count - 1))),
                          f"{obstacle.name} at {distances[first, k]:.2f} m, inside "
                          f"its {obstacle.clearance:.2f} m clearance")

    def pin_screened(self) -> None:
        """Keep every coarse leg verdict known now beyond :meth:`forget` (the warm-up's: the
        legs its chain search and shortcut screened, which the shortcut of every plan from the
        transport pose screens again)."""
        self._pinned_coarse.update(self._coarse_verdicts)

    def forget(self) -> None:
        """Drop the leg verdicts kept from earlier calls (:meth:`coarsely_refused`'s coarse ones,
        :meth:`verify_legs`'s) but those of pinned legs (the warm-up's): a benchmark times each
        plan from the same state.  Planning never needs it: a verdict depends on nothing but its
        leg."""
        self._coarse_verdicts.clear()
        self._coarse_verdicts.update(self._pinned_coarse)
        self._verified.clear()

    def coarsely_refused(self, paths: list[np.ndarray], check_step: float) -> np.ndarray:
        """For each path (waypoints), whether :meth:`verify_legs` refuses it on its coarse
        numpy pass alone, ``(len(paths),)``.

        Legs are screened once, in order: first legs of every path in one numpy batch, then the
        second legs of the paths still standing, and so on, each verdict then kept
        (:data:`COARSE_CACHE_LEGS`).  The staged, hub and lift paths of a plan share most of
        their legs (the same unfolding of the start, the same stretched boom; measured on
        power-line goals: 1 000-5 600 legs screened per plan, a quarter of them distinct), a
        leg's verdict depends on nothing but its ends, and from a start that no unfolding gets
        out of, no later leg of any path needs a look.
        """
        step = check_step * COARSE_STEP_FACTOR
        legs = [list(zip(path[:-1], path[1:])) for path in paths]
        keys = [[(a.tobytes(), b.tobytes(), step) for a, b in path_legs] for path_legs in legs]
        if len(self._coarse_verdicts) > COARSE_CACHE_LEGS + len(self._pinned_coarse):
            self.forget()                       # (never during a call: verify_legs reads them)
        refused = np.zeros(len(paths), dtype=bool)
        for k in range(max((len(path_keys) for path_keys in keys), default=0)):
            standing = [i for i in range(len(paths)) if not refused[i] and k < len(keys[i])]
            new = {keys[i][k]: legs[i][k] for i in standing
                   if keys[i][k] not in self._coarse_verdicts}
            if new:
                for key, verdict in zip(new, self._screen(list(new.values()), step)):
                    self._coarse_verdicts[key] = bool(verdict)
            for i in standing:
                refused[i] = self._coarse_verdicts[keys[i][k]]
        return refused

    def crossing_paths(self, paths: list[np.ndarray], check_step: float) -> np.ndarray:
        """Whether two arms cross anywhere along each path (waypoints), at the
        :meth:`plane_samples` of ``check_step`` that :meth:`verify_legs` checks, all paths in
        one numpy batch, ``(len(paths),)``."""
        samples, owner = _batch([np.vstack([self.plane_samples(a, b, check_step)
                                            for a, b in zip(path[:-1], path[1:])])
                                 for path in paths])
        return np.bincount(owner[self.self_collisions(samples)], minlength=len(paths)) > 0

    def _screen(self, legs: list[tuple[np.ndarray, np.ndarray]], step: float) -> np.ndarray:
        """Which ``legs`` the numpy layer alone finds crossing (at :meth:`plane_samples`) or
        inside a clearance (at samples ``step`` of boom motion apart), ``(len(legs),)``."""
        samples, owner = _batch([self.plane_samples(a, b, step) for a, b in legs])
        refused = np.bincount(owner[self.self_collisions(samples)], minlength=len(legs)) > 0
        rest = np.flatnonzero(~refused)
        if self.has_obstacles and rest.size:    # distances only for the legs crossings left
            samples, owner = _batch([check_samples(self.boom, *legs[i], step) for i in rest])
            inside = (self.obstacle_distances(samples, horizon=0.0)
                      < self.clearances).any(axis=1)
            refused[rest] = np.bincount(owner[inside], minlength=rest.size) > 0
        return refused

    def plane_samples(self, a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
        """Configurations along ``a -> b`` no more than ``step`` of the arms' motion in the boom
        plane apart (the boom-motion metric without the slew's lever): enough for crossings."""
        travel = float(np.abs(b - a) @ self._plane_levers)
        s = unit_fractions(max(2, int(np.ceil(travel / step)) + 1))[:, None]
        return a + s * (b - a)

    def _advance(self, a: np.ndarray, b: np.ndarray, travel: float,
                 check_step: float) -> tuple[np.ndarray, np.ndarray]:
        """Fractions along ``a -> b`` and FCL distances there, ``(S,)`` and ``(S, n_obstacles)``,
        refined until every stretch is covered by its ends' slacks or short (see
        :meth:`verify_legs`); stops at a violation.

        Coverage is decided per arm and obstacle, each arm's motion bounded by its own levers
        (:func:`.trajectory.arm_levers`): an arm that barely moves, or an obstacle far from the
        arm that moves most, no longer halves a stretch because another pair's slack is small
        at one end and another's at the other.  Where a stretch is halved, only its uncovered
        pairs are measured at the middle; a covered pair takes the bound its ends give there
        (``max(d_i, d_j) - length / 2``, still covering both halves) and is ``inf`` in the
        distances returned, which hold measured values only (FCL's, or a numpy bound beyond the
        margin as in :meth:`fcl_distances`).
        """
        arm_travel = np.abs(b - a) @ self._arm_levers.T          # (n_arms,)
        fractions = unit_fractions(max(2, min(ADVANCE_START_SAMPLES,
                                              int(np.ceil(travel / check_step)) + 1)))
        distances = self._arm_fcl_distances(a + fractions[:, None] * (b - a))
        estimated = np.zeros(distances.shape, dtype=bool)
        while True:
            slack = distances - self.clearances                   # (S, n_arms, n_obstacles)
            if (slack < 0.0).any():
                break
            step = np.diff(fractions)
            reach = step[:, None, None] * arm_travel[:, None]     # each arm's motion, a stretch
            long = step * travel > check_step
            uncovered = (slack[:-1] + slack[1:] < reach) & long[:, None, None]
            open_ = np.flatnonzero(uncovered.any(axis=(1, 2)))
            if not open_.size:
                break
            middle = (fractions[open_] + fractions[open_ + 1]) / 2.0
            wanted = uncovered[open_]
            new = self._arm_fcl_distances(a + middle[:, None] * (b - a), wanted=wanted)
            bound = np.maximum(distances[open_], distances[open_ + 1]) - reach[open_] / 2.0
            new = np.where(wanted, new, np.maximum(new, bound))
            order = np.argsort(np.concatenate((fractions, middle)), kind="stable")
            fractions = np.concatenate((fractions, middle))[order]
            distances = np.concatenate((distances, new))[order]
            estimated = np.concatenate((estimated, ~wanted))[order]
        return fractions, np.where(estimated, np.inf, distances).min(axis=1)

    def is_clear(self, q: np.ndarray) -> np.ndarray:
        """Whether each configuration is clear, ``(N,)`` bool: :meth:`verify`'s rules (no crossing,
        every clearance kept, obstacles by FCL where the numpy screen finds none broken) for
        the whole batch in one pass."""
        q = np.atleast_2d(q)
        bad = self.self_collisions(q)
        if self.has_obstacles:
            bad |= (self.obstacle_distances(q, horizon=0.0) < self.clearances).any(axis=1)
            rest = np.flatnonzero(~bad)
            if rest.size:
                bad[rest] = (self.fcl_distances(q[rest]) < self.clearances).any(axis=1)
        return ~bad

    def verify(self, q: np.ndarray) -> Verification:
        """Check configurations in order: limits are the caller's; clearances and self-collision
        are decided here, obstacle distances by FCL.

        A numpy screen comes first: its distances are distances of real points of the arms'
        centre lines, so never below the true distance, and a sample it finds inside a clearance
        is inside (no FCL needed to reject).  A batch that passes the screen is decided by FCL.
        (Measured: a failing obstacle plan tried ~140 candidate paths, 7.5 -> 2 s.)
        """
        q = np.atleast_2d(q)
        crossing = self.self_collisions(q)
        distances = self.obstacle_distances(q, horizon=0.0)
        if not (distances < self.clearances).any():
            distances = self.fcl_distances(q)
        violated = (distances < self.clearances).any(axis=1) if self.has_obstacles else \
            np.zeros(q.shape[0], dtype=bool)
        bad = np.flatnonzero(violated | crossing)
        min_clearance = float(distances.min()) if self.has_obstacles else None
        if not bad.size:
            return Verification(True, min_clearance, None, "")
        first = int(bad[0])
        if crossing[first]:
            reason = "two arms cross each other"
        else:
            k = int(np.argmin(distances[first] - self.clearances))
            obstacle = self.scene.obstacles[k]
            reason = (f"{obstacle.name} at {distances[first, k]:.2f} m, inside its "
                      f"{obstacle.clearance:.2f} m clearance")
        return Verification(False, min_clearance, first, reason)


def _batch(blocks: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The rows of ``blocks`` stacked, and the block each row came from."""
    return np.vstack(blocks), np.repeat(np.arange(len(blocks)), [len(b) for b in blocks])


def _arm_rotations(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Rotations whose z axis runs along each arm (FCL capsules lie along local z): columns
    ``side x axis``, ``side = axis x z`` (normalised; the y axis for a vertical arm) and the
    axis, the cross products written out (``np.cross`` cost a seventh of the final path
    checks' time)."""
    axis = end - start
    axis = axis / np.sqrt((axis * axis).sum(axis=-1, keepdims=True))
    ax, ay, az = axis[..., 0], axis[..., 1], axis[..., 2]
    norm = np.hypot(ax, ay)
    upright = norm <= 1e-9
    scale = 1.0 / np.where(upright, 1.0, norm)
    sx = np.where(upright, 0.0, ay * scale)               # axis x (0, 0, 1) = (ay, -ax, 0)
    sy = np.where(upright, 1.0, -ax * scale)
    rotation = np.empty(axis.shape + (3,))
    rotation[..., 0, 0] = sy * az                          # side x axis, side_z = 0
    rotation[..., 1, 0] = -sx * az
    rotation[..., 2, 0] = sx * ay - sy * ax
    rotation[..., 0, 1] = sx
    rotation[..., 1, 1] = sy
    rotation[..., 2, 1] = 0.0
    rotation[..., :, 2] = axis
    return rotation


def _fcl_geometry(obstacle: Obstacle) -> tuple[fcl.CollisionGeometry, fcl.Transform]:
    if obstacle.kind == "box":
        return fcl.Box(*obstacle.size), fcl.Transform(obstacle.rotation, obstacle.position)
    if obstacle.kind == "sphere":
        return fcl.Sphere(obstacle.radius), fcl.Transform(obstacle.position)
    if obstacle.kind == "cylinder":
        return (fcl.Cylinder(obstacle.radius, obstacle.length),
                fcl.Transform(obstacle.rotation, obstacle.position))
    if obstacle.kind == "power_line":
        rotation = _arm_rotations(obstacle.start[None], obstacle.end[None])[0]
        return fcl.Capsule(obstacle.radius, obstacle.length), fcl.Transform(rotation,
                                                                            obstacle.position)
    centre = np.array([0.0, 0.0, obstacle.z - GROUND_HALF_EXTENT])
    side = 2.0 * GROUND_HALF_EXTENT
    return fcl.Box(side, side, side), fcl.Transform(centre)
