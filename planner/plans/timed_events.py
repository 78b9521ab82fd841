"""Timed initial literals as the validator's events.

VAL executes a timed initial literal ``(at t l)`` as an instantaneous action
of its own at time ``t`` with no condition and the effect ``l``, found by
running it on constructed cases (``Validate -v`` names them "Timed Initial
Literal Action k"):

- it joins the happening of plan events within tolerance/10 of it, like
  any event (an action starting at 10 that needs a fact a literal adds at 10
  fails: the conditions of a happening see the state before it);
- it takes part in the mutual-exclusion test (an action ending at 19.999
  whose at-end condition tests a fact a literal deletes at 20 is a mutex
  violation, and so are two literals at one time that add and delete one
  fact);
- literals after the plan's last action still happen, and the goal is
  checked after the last of them; ``total-time`` is the end of the plan's
  last action, not of the last literal.

So each literal becomes a synthetic instantaneous :class:`GroundAction`
named ``at`` whose label is the literal as written, ``(at 10 (not (p a)))``,
and the validator's phases treat it as any other event.
"""

from __future__ import annotations

from planner.grounding.task import EMPTY_INDEX, Condition, Effect, GroundAction, GroundTask

__all__ = ["timed_actions"]


def timed_actions(task: GroundTask) -> list[tuple[float, GroundAction]]:
    """Per timed literal of ``task`` (in time order): its time and its action."""
    tl = task.timed
    if tl is None:
        return []
    out = []
    empty = Condition()
    for k in range(len(tl)):
        fact = tl.fact[k:k + 1]
        eff = Effect(add=fact, delete=EMPTY_INDEX) if tl.add[k] else Effect(add=EMPTY_INDEX,
                                                                              delete=fact)
        text = tl.text[k]
        action = GroundAction(name="at", args=(text[4:-1],), schema=-1, durative=False,
                              start=empty, overall=empty, end=empty, start_effect=eff,
                              end_effect=Effect())
        out.append((float(tl.time[k]), action))
    return out
