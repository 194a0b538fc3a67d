"""The two ways a plan ends early that callers catch: a refused goal and a cancelled plan."""


class GoalRejected(ValueError):
    """A goal that geometry alone rules out; the message says why."""


class PlanCancelled(Exception):
    """The caller's ``cancelled()`` said stop (a newer goal, an emergency stop)."""
