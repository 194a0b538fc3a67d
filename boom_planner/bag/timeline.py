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

"""Replaying a continuous-control session (re-target while moving, jog) on the bag's timeline.

A re-target is planned from where the executing trajectory has the boom at ``now +
handover_lead_s``, and the jog streams a trajectory per tick of a timer: both depend on *when*
the planner looks at its clock, which on a machine depends on how long planning takes and on
how the threads are scheduled.  So the replay (:func:`.replay.replay_bag` picks this mode for a
session with a jog or a goal planned while moving, :attr:`.session.Session.continuous`) starts
``planner_node`` with ``use_sim_time:=true`` and its ``/clock`` remapped to the replay's, and
is that clock: it publishes the bag's time, and advances it only when the planner has taken
what came before.  The planner takes every time decision from its node clock on simulated
time (see ``planner_node``), so its decisions become a function of the bag alone:

* inputs (``/joint_states``, ``/boom/goal``, ``/boom/jog``, stop, resume, obstacles) and the
  recorded executor events (``/boom/execution``, whose ``trajectory_stamp`` is rewritten to the
  stamp of the corresponding replayed trajectory; their ``starts_at`` and ``time_scale`` are the
  recorded executor's timing) go out at their recorded times on that clock;
* after a goal the clock stands still until its plan status (planning takes no time on it); a
  planner that says ``braking`` (``boom/planner_state``: it waits for the boom to stop before it
  plans) gets the clock running again;
* a goal the recording planned while moving is fed at the clock value its recorded handover
  stamp says the recorded planner read (``stamp - handover_lead_s``, to the nanosecond; a few
  milliseconds before the recorder's time when the planner had the goal first): what a plan
  that overran its handover time on the recording machine replanned at is the time of the
  replayed plan too;
* a jog: after each jog command the clock waits until the planner's state names it
  (``jog_stamp``); the planner re-phases its jog timer to the command that starts a jog, which
  the replay feeds at a time in phase with the recorded ticks (their stamps are ``now +
  period``); it then steps the clock to each recorded tick time (or to the timer's next due
  time when the recording has no more) and waits for that tick's trajectory or jog status.  An
  input recorded between the timer's due time and the tick is fed just before the due time, so
  that the tick fires at its recorded time, after it, as in the recording.  The executor's
  reports about the trajectory a tick starts from are put on the side of it that the tick's
  recorded first point says, and a jog command that changes the twist (the zero twist that
  ends a jog) on the side whose command gives the recorded tick's trajectory (the replay runs
  the planner's jog controller on the recorded state for both).

The replayed trajectories are compared as in a one-shot replay (positions, velocities,
``time_from_start``), and so are their header stamps where the planner takes them from its
clock: handovers and jog ticks must match the recorded ones within ``Tolerances.stamp``.  Plans
from rest are stamped when they are published, which on the held clock is their goal's time;
the recording's are its planning latency later, so their stamps are named as not compared.

Holding the clock instead of running it at the recorded rate is what makes the replay
independent of the machine: a plan that takes 0.4 s here and took 0.1 s in the recording sees
the same times.  What cannot match, and shows as differences: a recorded planner that braked
the boom to rest before planning (``braking``) resumes planning when its worker notices the
brake ended, which the clock does not hold; an executor report whose start time differs from
the trajectory's stamp by nanoseconds leaves no trace in the tick's first point, so which side
of a tick the recorded planner had it on stays open (differences of 1e-8 rad); and a loaded
recording planner can read its jog state from something the bag does not show (seen once in
nine recordings: 1e-4 rad from one tick on).  A twist change the bag cannot order against a
tick is named as a finding when the replay differs after it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

from boom_planner.ros.messages import stamp_seconds, stamp_text, to_time

from .compare import Difference, status_values
from .errors import ReplayError
from .session import EXECUTION, Event, Session

#: How far (ns) around its estimate a clock value that gives a recorded stamp is looked for (the
#: planner works in float seconds: about 240 ns apart at today's epoch).
STAMP_SEARCH = 2000
#: How long (s) the replay waits for the planner to count a joint state it fed (they go best
#: effort, as from a sensor; one that does not arrive is counted lost).
STATE_WAIT = 2.0
#: A jog command that changes the twist recorded this close (ns) to a jog tick may have reached
#: the recorded planner on the other side of it (:func:`_order_twist_changes`).
ORDER_WINDOW = 20_000_000
#: How much closer (rad) another order must bring the tick's first point to the recorded one to
#: be taken instead of the bag's (a recorded trajectory's times are rounded to the nanosecond).
ORDER_EVIDENCE = 1e-7
TRAJECTORY = "/boom/joint_trajectory"
STATUS = "/boom/plan_status"


def ns_of(stamp: Any) -> int:
    """A ``builtin_interfaces/Time`` in nanoseconds."""
    return int(stamp.sec) * 10**9 + int(stamp.nanosec)


def clock_for(stamp_ns: int, offset: float) -> int:
    """The clock value (ns) at which the planner, adding ``offset`` seconds to its clock as it
    does (``now + handover_lead_s``, ``now + period``), gets the stamp ``stamp_ns``; the nearest
    estimate when none gives it exactly."""
    estimate = stamp_ns - round(offset * 1e9)
    for delta in sorted(range(-STAMP_SEARCH, STAMP_SEARCH + 1), key=abs):
        if ns_of(to_time((estimate + delta) * 1e-9 + offset)) == stamp_ns:
            return estimate + delta
    return estimate


def tick_phase(ticks: list[int], period: int) -> int:
    """The phase (ns, modulo ``period``) of the timer whose callbacks read the clock at
    ``ticks``: one that puts each tick in a period of its own (a callback can run late, the next
    one on time), and of those the one after which the latest tick is least late."""
    def consistent(phase: int) -> bool:
        slots = [(t - phase) // period for t in ticks]
        return all(b > a for a, b in zip(slots, slots[1:]))

    candidates = sorted({t % period for t in ticks})
    pool = [p for p in candidates if consistent(p)] or candidates
    return min(pool, key=lambda p: max((t - p) % period for t in ticks))


@dataclass
class Feed:
    """An input or executor event, the clock value it is fed at, and for a jog command that
    starts a jog the recorded tick times (ns) of that jog."""

    at: int
    event: Event
    ticks: list[int] = field(default_factory=list)
    ended: int | None = None        # bag time of the status that ended that jog


def _plans(session: Session) -> dict[str, dict[str, str]]:
    """Recorded status values of each planned goal, by the stamp text of its trajectory."""
    plans = {}
    for event in session.outputs.get(STATUS, []):
        values = status_values(event.msg)
        if event.msg.level == DiagnosticStatus.OK and "trajectory_stamp" in values:
            plans[values["trajectory_stamp"]] = values
    return plans


def is_jog_status(status: Any) -> bool:
    return status.name.endswith(": jog")


def ns_of_text(text: str) -> int | None:
    """A ``sec.nanosec`` stamp text in nanoseconds (None if it is not one)."""
    sec, _, nanosec = text.partition(".")
    try:
        return int(sec) * 10**9 + int(nanosec or 0)
    except ValueError:
        return None


#: What a jog tick would stream: (q, qd, jog message, dt, now) -> its positions, or None.
Predict = Callable[[np.ndarray, np.ndarray, Any, float, float], "np.ndarray | None"]


def build_timeline(session: Session, lead: float, period: int,
                   predict: Predict | None = None) -> list[Feed]:
    """Every input and executor event with the clock value to feed it at (see the module
    docstring), in feeding order; ``predict`` (the planner's jog controller) tells which side
    of a tick a twist change recorded near it was on."""
    plans = _plans(session)
    handovers = {v.get("goal_stamp"): ns_of_text(v["trajectory_stamp"])
                 for v in plans.values() if v.get("handover") == "moving"}
    # The recorded jog ticks: trajectories no goal's status names, (bag time, tick's clock).
    ticks = [(e.stamp, clock_for(ns_of(e.msg.header.stamp), period * 1e-9))
             for e in session.outputs.get(TRAJECTORY, [])
             if stamp_text(e.msg.header.stamp) not in plans]
    # A jog ends with its status (ended, stopped), a goal or a stop.
    jog_statuses = [e.stamp for e in session.outputs.get(STATUS, []) if is_jog_status(e.msg)]
    ends = sorted(jog_statuses
                  + [e.stamp for e in session.inputs if e.topic in ("/boom/goal", "/boom/stop")])
    feeds: list[Feed] = []
    jog_until: float | None = None      # bag time the jog in progress ends at (None: no jog)
    for event in sorted(session.inputs + session.executions, key=lambda e: e.stamp):
        feed = Feed(event.stamp, event)
        if jog_until is not None and event.stamp > jog_until:
            jog_until = None
        if event.topic == "/boom/goal":
            at = handovers.get(stamp_text(event.msg.header.stamp))
            if at is not None:      # the planner may have had it before the recorder
                feed.at = clock_for(at, lead)
        elif event.topic == "/boom/jog" and jog_until is None and _moves(event.msg):
            jog_until = next((t for t in ends if t >= event.stamp), float("inf"))
            feed.ended = int(jog_until) if jog_until in jog_statuses else None
            feed.ticks = sorted(c for b, c in ticks if event.stamp <= b <= jog_until)
            if feed.ticks:      # in phase with the recorded ticks, one period before the first
                first = feed.ticks[0] - period
                feed.at = first - (first - tick_phase(feed.ticks, period)) % period
        feeds.append(feed)
    _order_around_ticks(session, feeds, plans, period)
    if predict is not None:
        _order_twist_changes(session, feeds, plans, period, predict)
    return sorted(feeds, key=lambda f: f.at)


def _order_twist_changes(session: Session, feeds: list[Feed], plans: dict[str, Any],
                         period: int, predict: Predict) -> None:
    """Put a jog command that changes the twist, recorded within :data:`ORDER_WINDOW` of a
    jog tick, on the side of the tick whose command gives the recorded tick's trajectory."""
    recorded = session.outputs.get(TRAJECTORY, [])
    jogs = [f for f in feeds if f.event.topic == "/boom/jog"]
    scales = [(e.stamp, status_values(e.msg).get("time_scale", "")) for e in session.executions]
    for a, b in zip(jogs, jogs[1:]):
        if b.ticks or _twist(a.event.msg) == _twist(b.event.msg):
            continue
        for i in range(1, len(recorded)):
            msg = recorded[i].msg
            if stamp_text(msg.header.stamp) in plans:
                continue
            tick = clock_for(ns_of(msg.header.stamp), period * 1e-9)
            if abs(b.event.stamp - tick) > ORDER_WINDOW:
                continue
            at = tick * 1e-9 + period * 1e-9
            before = recorded[i - 1].msg
            scale = _number(next((v for t, v in reversed(scales) if t <= tick), "1"), 1.0)
            state = _state(before, ns_of(before.header.stamp) * 1e-9, scale, at)
            try:
                want = np.array([p.positions for p in msg.points], dtype=float)
            except ValueError:
                continue
            if state is None:
                continue
            errors = []
            for command in (a.event.msg, b.event.msg):
                got = predict(*state, command, period * 1e-9 * scale, at)
                errors.append(float(np.max(np.abs(got - want)))
                              if got is not None and got.shape == want.shape else np.inf)
            if errors[1] < errors[0]:
                b.at = min(b.at, tick - 1)
            elif errors[0] < errors[1]:
                b.at = max(b.at, tick)


def _number(text: str, default: float) -> float:
    try:
        return float(text)
    except ValueError:
        return default


def _state(msg: Any, starts_at: float, scale: float, at: float
           ) -> tuple[np.ndarray, np.ndarray] | None:
    """Position and velocity on the trajectory ``msg`` at ``at`` (as the planner samples it)."""
    t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points])
    try:
        q = np.array([p.positions for p in msg.points], dtype=float)
        qd = np.array([p.velocities for p in msg.points], dtype=float)
    except ValueError:
        return None
    if q.ndim != 2 or qd.shape != q.shape or not t.size:
        return None
    tau = float(np.clip((at - starts_at) * scale, 0.0, t[-1]))
    return (np.array([np.interp(tau, t, q[:, j]) for j in range(q.shape[1])]),
            np.array([np.interp(tau, t, qd[:, j]) for j in range(q.shape[1])]))


def _order_around_ticks(session: Session, feeds: list[Feed], plans: dict[str, Any],
                        period: int) -> None:
    """Put each executor report about the trajectory a jog tick starts from on the side of the
    tick the recorded planner had it on, read off the tick's first point (a loaded planner
    took one 110 ms after the recorder).

    A tick starts where the trajectory executing before it has the boom one period later, with
    the start time the executor reported for it (``accepted``, ``started``) if the planner had
    that report already: the bag's order (the recorder's, which can differ from the planner's
    by a few milliseconds) unless another clearly gives the recorded first point better.
    """
    recorded = session.outputs.get(TRAJECTORY, [])
    reports = [f for f in feeds if f.event.topic == EXECUTION and
               status_values(f.event.msg).get("event") in ("accepted", "started")]
    for i in range(1, len(recorded)):
        if stamp_text(recorded[i].msg.header.stamp) in plans:
            continue
        tick = clock_for(ns_of(recorded[i].msg.header.stamp), period * 1e-9)
        before = recorded[i - 1].msg
        name = stamp_text(before.header.stamp)
        near = [f for f in reports if status_values(f.event.msg).get("trajectory_stamp") == name]
        if not near:
            continue
        starts = [ns_of(before.header.stamp)] + [
            ns_of_text(status_values(f.event.msg).get("starts_at", name)) for f in near]
        try:
            scale = float(status_values(near[0].event.msg).get("time_scale", "1"))
        except ValueError:
            continue
        if None in starts or not recorded[i].msg.points:
            continue        # not the executor's events as it writes them: the bag's order
        first = np.asarray(recorded[i].msg.points[0].positions, dtype=float)
        errors = [_error(before, start * 1e-9, scale, tick * 1e-9 + period * 1e-9, first)
                  for start in starts]
        had = sum(f.event.stamp < tick for f in near)      # the bag's order, unless clearly not
        best = int(np.argmin(errors))
        if errors[best] < errors[had] - ORDER_EVIDENCE:
            had = best
        for k, f in enumerate(near):
            f.at = min(f.at, tick - 1) if k < had else max(f.at, tick)


def _error(msg: Any, starts_at: float, scale: float, at: float, first: np.ndarray) -> float:
    """How far ``msg`` (executing from ``starts_at`` at ``scale``) has the boom at ``at`` from
    ``first`` (rad, any joint)."""
    t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points])
    try:
        q = np.array([p.positions for p in msg.points], dtype=float)
    except ValueError:
        return np.inf
    if q.ndim != 2 or not t.size:
        return np.inf
    tau = float(np.clip((at - starts_at) * scale, 0.0, t[-1]))
    position = np.array([np.interp(tau, t, q[:, j]) for j in range(q.shape[1])])
    return float(np.max(np.abs(position - first))) if position.shape == first.shape else np.inf


def _moves(msg: Any) -> bool:
    t, r = msg.twist.linear, msg.twist.angular
    return any(v != 0.0 for v in (t.x, t.y, t.z, r.x, r.y, r.z))


def remapped_execution(msg: DiagnosticStatus, recorded_index: dict[str, int],
                       replayed: list[Any]) -> DiagnosticStatus | None:
    """The recorded executor event ``msg`` about the replayed trajectory that corresponds to the
    recorded one it names (same index), or None when there is none (yet)."""
    values = status_values(msg)
    index = recorded_index.get(values.get("trajectory_stamp", ""))
    if index is None or index >= len(replayed):
        return None
    values["trajectory_stamp"] = stamp_text(replayed[index].header.stamp)
    event = DiagnosticStatus(level=msg.level, name=msg.name, message=msg.message,
                             hardware_id=msg.hardware_id)
    event.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    return event


def stamp_differences(session: Session, replayed: list[Any],
                      tolerance: float) -> list[Difference]:
    """Header stamps of the replayed trajectories that the planner takes from its clock
    (handovers, jog ticks) against the recorded ones (see the module docstring)."""
    plans = _plans(session)
    recorded = session.outputs.get(TRAJECTORY, [])
    references = sorted(e.stamp for e in session.inputs
                        if e.topic in ("/boom/goal", "/boom/jog"))
    differences = []
    for i, (old, new) in enumerate(zip(recorded, replayed)):
        plan = plans.get(stamp_text(old.msg.header.stamp))
        if plan is not None and plan.get("handover") != "moving":
            continue
        delta = (ns_of(new.header.stamp) - ns_of(old.msg.header.stamp)) * 1e-9
        if abs(delta) > tolerance:
            before = [t for t in references if t <= old.stamp]
            since = before[-1] if before else old.stamp
            what = "handover" if plan is not None else "jog tick"
            new_after = (ns_of(new.header.stamp) - since) * 1e-9
            old_after = (ns_of(old.msg.header.stamp) - since) * 1e-9
            differences.append(Difference(TRAJECTORY, i, (
                f"{what} stamped {new_after:.6f} s after its goal or jog command vs recorded "
                f"{old_after:.6f} s (diff {delta:+.2g} s)")))
    return differences


def _twist(msg: Any) -> tuple[float, ...]:
    t, r = msg.twist.linear, msg.twist.angular
    return (t.x, t.y, t.z, r.x, r.y, r.z)


def ambiguous_ticks(session: Session, period: int) -> list[tuple[int, str]]:
    """Recorded jog ticks the bag cannot order an input against: a jog command that changes the
    twist (the zero twist that ends a jog, say) recorded within :data:`ORDER_WINDOW` of the
    tick.  Whether the recorded planner had it at that tick is not in the bag (its receipt and
    the recorder's are milliseconds apart); the replay infers it from the tick's trajectory.
    (index of the trajectory, what to say when the replay differs from there on)."""
    plans = _plans(session)
    jogs = [e for e in session.inputs if e.topic == "/boom/jog"]
    changes = [b for a, b in zip(jogs, jogs[1:]) if _twist(a.msg) != _twist(b.msg)]
    found = []
    for i, event in enumerate(session.outputs.get(TRAJECTORY, [])):
        if stamp_text(event.msg.header.stamp) in plans:
            continue
        tick = clock_for(ns_of(event.msg.header.stamp), period * 1e-9)
        for jog in changes:
            if abs(jog.stamp - tick) <= ORDER_WINDOW:
                found.append((i, f"the jog command recorded {(jog.stamp - tick) * 1e-6:+.1f} ms "
                                 f"from this recorded tick changes the twist; whether the "
                                 f"recorded planner had it at the tick is not in the bag (the "
                                 f"replay took the side its jog controller agrees with)"))
    return found


def jog_acknowledged(state: DiagnosticStatus | None, msg: Any, clock: int) -> bool:
    """Whether the planner's state names the jog command ``msg`` (fed at ``clock``) as the newest
    it took."""
    if state is None:
        return False
    text = status_values(state).get("jog_stamp")
    if text is None:
        return False
    want = stamp_seconds(msg.header.stamp) or clock * 1e-9
    return abs(float(text) - want) <= 1e-6


def recorded_trajectory_index(session: Session) -> dict[str, int]:
    """Index of each recorded trajectory by its stamp text (what executor events name)."""
    return {stamp_text(e.msg.header.stamp): i
            for i, e in enumerate(session.outputs.get(TRAJECTORY, []))}


def missing_execution(session: Session) -> list[Difference]:
    """A finding when a continuous session lacks the executor's events it needs."""
    if session.executions:
        return []
    return [Difference(EXECUTION, None, (
        "not recorded, but this session re-targets or jogs: without the executor's events the "
        "planner has no confirmed trajectory to hand over from, so the replay cannot plan as "
        "the recording did (record /boom/execution with the session)"))]


class TimelineReplayer:
    """One replay of a continuous session into a connected planner on the replay's clock.

    ``node`` is the replay's node (:class:`.replay._ReplayNode`): its publishers, the outputs
    and planner state it collects, :meth:`set_clock` and :meth:`wait`.
    """

    def __init__(self, node: Any, session: Session, lead: float, period: int,
                 plan_timeout: float, sync_timeout: float, predict: Predict | None = None
                 ) -> None:
        self.node = node
        self.session = session
        self.period = period
        self.plan_timeout = plan_timeout
        self.sync_timeout = sync_timeout
        self.feeds = build_timeline(session, lead, period, predict)
        self.recorded_index = recorded_trajectory_index(session)
        self.clock = 0
        self.jogging = False
        self.next_call = 0          # when the planner's jog timer is due next
        self.ticks: list[int] = []  # recorded tick times of the jog in progress
        self.ended: int | None = None   # bag time of the recorded status that ended it
        self.braking: str | None = None     # goal stamp of a plan waiting for the boom
        self.skipped = 0            # executor events about trajectories the replay did not make
        self.lost = 0               # joint states the planner did not hear (best effort)
        self.sent: dict[str, int] = {}      # joint states, executor events: the planner's count

    # ---- the clock -------------------------------------------------------------------------
    def _advance(self, at: int) -> None:
        """Move the clock to ``at`` and wait until the planner's clock is there."""
        self._settle()
        if at <= self.clock:
            return
        self.clock = at
        self.node.set_clock(at)
        text = f"{at // 10**9}.{at % 10**9:09d}"
        if not self.node.wait(lambda: self._state().get("clock") == text, self.sync_timeout):
            raise ReplayError(f"the planner's clock did not reach the replay's {text} within "
                              f"{self.sync_timeout:g} s (is it on the replay's /clock?)")

    def _state(self) -> dict[str, str]:
        state = self.node.planner_state
        return {} if state is None else status_values(state)

    def _settle(self) -> None:
        """A plan that waited for the boom and is planning again holds the clock too."""
        if self.braking is None:
            return
        state = self._state()
        if state.get("state") == "braking" and state.get("goal_stamp") == self.braking:
            return
        self._wait_for_goal(self.braking)

    # ---- the run ---------------------------------------------------------------------------
    def run(self) -> None:
        if not self.feeds:
            return
        self._start(self.feeds[0].at)
        k = 0
        while k < len(self.feeds) or self.jogging:
            feed = self.feeds[k] if k < len(self.feeds) else None
            at = None if feed is None else feed.at
            if self.jogging:
                tick = self._tick_time()
                if at is None or at >= tick:
                    self._tick(tick)
                    continue
                if at >= self.next_call:        # recorded after the timer was due: before it
                    at = self.next_call - 1
            self._feed(feed, at)
            k += 1
        self._settle()

    def _start(self, at: int) -> None:
        """Set the clock and wait until the planner runs on it (its markers, drawn by a timer
        on its clock, come once the clock has reached it)."""
        count = len(self.node.markers)
        self.sent = {key: self._count(key) for key in ("joint_states", "executions")}
        self._advance(at)
        if not self.node.wait(lambda: any(
                all(ns_of(m.header.stamp) >= at for m in msg.markers if m.header.stamp.sec)
                for _, msg in self.node.markers[count:]), self.sync_timeout):
            raise ReplayError(f"the planner did not follow the replay's clock within "
                              f"{self.sync_timeout:g} s (no boom/markers on it): is it running "
                              f"with use_sim_time:=true?")

    def _feed(self, feed: Feed, at: int) -> None:
        self._advance(at)
        event = feed.event
        node = self.node
        if event.topic == "/joint_states":
            node.publishers_[event.topic].publish(event.data)
            if not self._heard("joint_states", STATE_WAIT):
                self.lost += 1      # subscribed best effort: lost, as a sensor's can be
                self.sent["joint_states"] = self._count("joint_states")
        elif event.topic == EXECUTION:
            msg = remapped_execution(event.msg, self.recorded_index,
                                     node.outputs[TRAJECTORY])
            if msg is None:
                self.skipped += 1
                return
            node.publishers_[EXECUTION].publish(msg)
            if not self._heard("executions", self.sync_timeout):
                raise ReplayError(f"the planner's boom/planner_state did not count the executor "
                                  f"event at {event.stamp} within {self.sync_timeout:g} s")
        elif event.topic == "/boom/goal":
            self.jogging = False
            node.publishers_[event.topic].publish(event.data)
            self._wait_for_goal(stamp_text(event.msg.header.stamp))
        elif event.topic == "/boom/jog":
            self._jog(feed)
        else:       # obstacles, stop, resume: the planner has them once its reader acked them
            if event.topic == "/boom/stop":
                self.jogging = False
            node.publishers_[event.topic].publish(event.data)
            node.acked(event.topic, self.sync_timeout)

    def _count(self, key: str) -> int:
        return int(self._state().get(key, "0"))

    def _heard(self, key: str, timeout: float) -> bool:
        """Count one more ``key`` sent; wait until the planner's state counts it too."""
        self.sent[key] = self.sent.get(key, 0) + 1
        return self.node.wait(lambda: self._count(key) >= self.sent[key], timeout)

    def _wait_for_goal(self, stamp: str) -> None:
        """Hold the clock until the goal's status, or until the planner waits for the boom."""
        statuses = self.node.outputs[STATUS]

        def answered() -> bool:
            return any(status_values(s).get("goal_stamp") == stamp for s in statuses)

        def braking() -> bool:
            state = self._state()
            return state.get("state") == "braking" and state.get("goal_stamp") == stamp

        if not self.node.wait(lambda: answered() or braking(), self.plan_timeout):
            raise ReplayError(f"no plan status for goal {stamp} within {self.plan_timeout:g} s")
        self.braking = None if answered() else stamp
        status = next((s for s in statuses if status_values(s).get("goal_stamp") == stamp), None)
        published = None if status is None else status_values(status).get("trajectory_stamp")
        if published is not None:   # its commands come on other topics: before they are fed on
            self.node.wait(lambda: any(stamp_text(t.header.stamp) == published
                                       for t in self.node.outputs[TRAJECTORY]),
                           self.sync_timeout)

    def _jog(self, feed: Feed) -> None:
        statuses = self.node.outputs[STATUS]
        before = len(statuses)
        self.node.publishers_["/boom/jog"].publish(feed.event.data)
        if not self.node.wait(lambda: jog_acknowledged(self.node.planner_state, feed.event.msg,
                                                       self.clock)
                              or len(statuses) > before, self.sync_timeout):
            raise ReplayError(f"the planner's boom/planner_state did not name the jog command "
                              f"at {feed.event.stamp} within {self.sync_timeout:g} s")
        if not self.jogging and self._state().get("jogging") == "yes":
            self.jogging = True     # its timer is re-phased to now
            self.next_call = self.clock + self.period
            self.ticks = list(feed.ticks)
            self.ended = feed.ended

    def _tick_time(self) -> int:
        """The recorded time of the planner's next jog tick; after the recorded ticks, the
        bag time of the recorded jog status that ended the jog (the tick that found the boom at
        rest read its clock shortly before: at rest then, at rest at the status), else the
        timer's next due time."""
        self.ticks = [t for t in self.ticks if t >= self.next_call]
        if self.ticks:
            return self.ticks[0]
        if self.ended is not None and self.ended >= self.next_call:
            return self.ended
        return self.next_call

    def _tick(self, at: int) -> None:
        outputs = self.node.outputs

        def produced() -> int:
            return len(outputs[TRAJECTORY]) + sum(is_jog_status(s) for s in outputs[STATUS])

        ended = sum(is_jog_status(s) for s in outputs[STATUS])
        before = produced()
        self._advance(at)
        if not self.node.wait(lambda: produced() > before or
                              self._state().get("jogging") == "no", self.sync_timeout):
            raise ReplayError(f"no jog tick from the planner at {stamp_text(to_time(at * 1e-9))} "
                              f"within {self.sync_timeout:g} s")
        phase = self.next_call % self.period
        self.next_call = at + self.period - (at - phase) % self.period
        if sum(is_jog_status(s) for s in outputs[STATUS]) > ended or \
                self._state().get("jogging") == "no":
            self.jogging = False
