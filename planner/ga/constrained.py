"""PDDL 3 state-trajectory constraints in the search: a post-pass over the
kernel's walk, and the goal the search aims at.

The kernel does not keep the states a row goes through (only the final
one, and the states before each gene of one recorded row), and a durative
row's happenings are in time order, not gene order; so the constraints
are checked after the walk: per feasible row (every step applies, the
search's goal holds) its applied steps (with the snap
walk's times for a durative task: the plan that would be written), their
trajectory (:func:`planner.grounding.trajectory.states_of`) and the oracle
(:func:`planner.grounding.trajectory.check`).  A broken hard constraint
counts as an unmet goal atom (the fitness' level one, ``p_goal``), scaled
into (0.5, 1] by how badly it broke (the share of states an ``always`` is
false in, how late a ``within`` came: a gradient the bare count lacks), and
makes the row infeasible; a broken constraint preference costs what the
metric pays for one more ``(is-violated name)``, in the energy term, as
the goal preferences do, and so does each violation of a durative
action's ``over all`` preference (counted on the same trajectory,
:func:`planner.grounding.preferences.during_violations`).  Rows are
remembered by their active genes, so a row met again costs a dictionary
look-up.  A task without constraints or ``over all`` preferences never
comes here: its runs are bit-identical to what they were.

The post-pass judges; :func:`search_goal` guides: the formulas a plan that
keeps the constraints must hold at its end (``at end`` ones, and
``within``/``sometime`` formulas that no action can make false once true,
trucks' ``(delivered ?p ?l)``) are added to the goal the search (its
relaxed heuristics, its construction, its goal count) aims at.  The
validator judges plans on the task's own goal and constraints.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from planner.grounding import trajectory
from planner.grounding.preferences import during_violations, has_during
from planner.grounding.task import EMPTY_INDEX, Condition, GroundConstraint, GroundTask
from planner.tolerance import VAL_TOLERANCE

#: the most goal alternatives :func:`search_goal` multiplies out
MAX_GOAL_ALTERNATIVES = 64


def _deleted(task: GroundTask) -> np.ndarray:
    """bool[F]: the facts some action deletes (at start or at end, or in a
    conditional effect)."""
    out = np.zeros(task.num_facts, dtype=bool)

    def mark(e) -> None:
        out[e.delete] = True
        for c in e.conditional:
            mark(c.effect)

    for a in task.actions:
        mark(a.start_effect)
        mark(a.end_effect)
    return out


def _ends_true(c: GroundConstraint, deleted: np.ndarray) -> bool:
    """Whether every plan that keeps ``c`` holds its formula at the end."""
    if c.preference is not None:
        return False
    if c.op == "at-end":
        return True
    if c.op in ("within", "sometime") and len(c.formulas[0]) == 1:
        f = c.formulas[0][0]
        # true once, true for good: no negative part, no numeric part, no
        # fact an action deletes
        return not len(f.neg) and not f.numeric and not deleted[f.pos].any()
    return False


def _merge(a: Condition, b: Condition) -> Condition | None:
    pos = np.union1d(a.pos, b.pos).astype(np.int32)
    neg = np.union1d(a.neg, b.neg).astype(np.int32)
    if np.intersect1d(pos, neg).size:
        return None
    numeric = a.numeric + tuple(n for n in b.numeric if n not in a.numeric)
    return Condition(pos if len(pos) else EMPTY_INDEX, neg if len(neg) else EMPTY_INDEX,
                     numeric)


def search_goal(task: GroundTask) -> GroundTask:
    """``task`` with the end-state formulas of its hard constraints added to
    its goal (see the module docstring); ``task`` itself when there are none
    (or multiplying the alternatives out would pass
    :data:`MAX_GOAL_ALTERNATIVES`: that formula is then left to the
    post-pass)."""
    if not task.constraints:
        return task
    deleted = _deleted(task)
    goal = task.goal
    changed = False
    for c in task.constraints:
        if not _ends_true(c, deleted) or len(goal) * len(c.formulas[0]) > MAX_GOAL_ALTERNATIVES:
            continue
        merged = tuple(m for g in goal for f in c.formulas[0]
                       if (m := _merge(g, f)) is not None)
        if merged:
            goal, changed = merged, True
    return replace(task, goal=goal) if changed else task


def judged(task: GroundTask) -> bool:
    """Whether the post-pass judges ``task``'s rows: it has constraints or
    ``over all`` preferences."""
    return bool(task.constraints) or has_during(task)


def broken_counts(task: GroundTask, steps, price: np.ndarray) -> tuple[float, float]:
    """How badly the applied ``steps`` (a
    :class:`planner.ga.sim.fitness.TimedSteps`) break the hard constraints
    (per broken one ``(1 + degree) / 2``, in (0.5, 1]: a plan closer to
    keeping it ranks better, every broken one counts), and what the
    constraint preferences they break cost: per broken ground instance
    ``price[counter]`` (float64[N], what the metric pays per unit of each
    fluent, as the goal preferences are priced)."""
    states = trajectory.states_of(task, steps.actions, steps.start, steps.duration)
    hard, cost = 0.0, 0.0
    for b in trajectory.check(task, states):
        name = b.constraint.preference
        if name is None:
            hard += (1.0 + b.degree) / 2
        elif name and task.preferences is not None:
            cost += float(price[task.preferences.counter_of(name)])
    if has_during(task) and steps.start is not None:
        labels = [task.actions[a].label for a in steps.actions]
        spans = [(lb, s, s + d) for lb, s, d in zip(labels, steps.start, steps.duration)]
        for _, g, n in during_violations(task, states, spans, VAL_TOLERANCE / 10):
            cost += n * float(price[g.counter])
    return hard, cost
