"""A grounded task with another initial state and goal, without grounding again.

Re-planning (:mod:`planner.api.replanning`) searches the state of a mission at its
re-planning time: the same domain and objects, other facts, fluent values
and goals.  Grounding that state problem again costs about as much as
everything else a warm re-plan does (docs/tuning.md#grounding-measurements),
so when it is safe the old task is kept and only its ``init``,
``init_values``, ``goal`` and ``metric`` are replaced (:func:`restate`);
its ``actions`` tuple is the same object, so what is keyed on it (the
kernel's arrays, :func:`planner.ga.sim.fitness.prepare`; the scheduler's data)
is reused too.

When it is safe: the grounder folds the static predicates and functions
(those no effect changes) into the actions and keeps the actions that are
reachable from the initial state ignoring deletes and numbers.  So the new
problem must have

- the same objects (an event that adds one needs new actions),
- the same static facts and static function values,
- no timed initial literals and no derived predicates (their grounding
  depends on the problem: left to the grounder),
- every true fact among the facts the old task can reach (its initial ones
  and every action's adds): then what the new state reaches ignoring
  deletes is a subset, the grounder would keep a subset of the old actions
  (the others can never apply: no search or validation uses them), and the
  negative conditions the old numbering folded away (on facts never
  reached) are on facts the new state never reaches either,
- every fluent with a value, and every goal fact and fluent, numbered by
  the old task,
- its goal reachable ignoring deletes from the new state (else the
  grounder's diagnosis says why it is unsolvable: left to it).

Otherwise :func:`restate` answers None and the caller grounds the problem.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from planner.grounding import task as T
from planner.grounding.context import build_context
from planner.grounding.instantiate import instantiate, resolver
from planner.grounding.linear import linearize
from planner.grounding.normalize import DNFTooLarge, dnf, nnf
from planner.grounding.numbering import Numbering
from planner.pddl import model as M


@dataclasses.dataclass(frozen=True)
class _Relaxed:
    """What a task's actions reach ignoring deletes, in the form a fixpoint
    from any state needs (built once per actions tuple, see :func:`_relaxed`)."""

    added: np.ndarray                     # bool[F]: added by some action
    pre: tuple[tuple[int, ...], ...]      # per action, its relaxed precondition facts
    adds: tuple[tuple[int, ...], ...]     # per action, every fact it may add
    needs: tuple[tuple[int, ...], ...]    # per fact, the actions whose pre has it
    deletable: np.ndarray                 # bool[F]: some action may delete it


def shared(task: T.GroundTask) -> dict | None:
    """A dict for what depends only on ``task``'s actions (the kernel's
    arrays, the scheduler's data), shared by every task with those actions
    and kept while they live; None unless :func:`keep_for_replans` was
    called for them (a task that is not re-planned keeps nothing)."""
    return T.tables_of(task).replan


def keep_for_replans(task: T.GroundTask) -> None:
    """Keep what depends on ``task``'s actions (:func:`shared`) from now on:
    for a task that re-plans will be given again (a restated or an
    extended task, grounding/extend.py)."""
    tables = T.tables_of(task)
    if tables.replan is None:
        tables.replan = {}


def forget(task: T.GroundTask) -> None:
    """Drop every table kept for ``task``'s actions (the relaxed
    reachability data, the shared dict, the action index, an extension):
    the next re-plan starts as the first one did (for measuring it,
    ``bench/bench_replan.py``)."""
    T.tables_of(task).clear()


def _effect_facts(e: T.Effect, which: str) -> list[int]:
    out = list(getattr(e, which).tolist())
    for ce in e.conditional:
        out.extend(_effect_facts(ce.effect, which))
    return out


def _relaxed(task: T.GroundTask) -> _Relaxed:
    """The relaxed reachability data of ``task``'s actions (kept with them)."""
    tables = T.tables_of(task)
    if tables.relaxed is not None:
        return tables.relaxed
    F = task.num_facts
    added = np.zeros(F, dtype=bool)
    deletable = np.zeros(F, dtype=bool)
    pre, adds = [], []
    needs: list[list[int]] = [[] for _ in range(F)]
    for i, a in enumerate(task.actions):
        add = _effect_facts(a.start_effect, "add") + _effect_facts(a.end_effect, "add")
        dele = _effect_facts(a.start_effect, "delete") + _effect_facts(a.end_effect, "delete")
        start_add = set(a.start_effect.add.tolist())
        p = set(a.start.pos.tolist())
        p |= (set(a.overall.pos.tolist()) | set(a.end.pos.tolist())) - start_add
        p_t = tuple(sorted(p))
        pre.append(p_t)
        adds.append(tuple(add))
        for f in p_t:
            needs[f].append(i)
        added[add] = True
        deletable[dele] = True
    tables.relaxed = _Relaxed(added, tuple(pre), tuple(adds), tuple(map(tuple, needs)), deletable)
    return tables.relaxed


def can_reach(task: T.GroundTask) -> np.ndarray:
    """bool[F]: the facts ``task`` can reach, ignoring deletes: initial or
    added by some action."""
    return np.asarray(task.init, dtype=bool) | _relaxed(task).added


def relaxed_reachable(task: T.GroundTask, init: np.ndarray) -> np.ndarray:
    """The facts reachable from ``init`` (bool[F]) with ``task``'s actions,
    ignoring deletes, negative and numeric conditions (the grounder's
    relaxation)."""
    r = _relaxed(task)
    reached = np.asarray(init, dtype=bool).copy()
    missing = [len(p) for p in r.pre]
    queue = [int(f) for f in np.flatnonzero(reached)]
    fire = [i for i, n in enumerate(missing) if n == 0]

    def fired(i: int) -> None:
        for f in r.adds[i]:
            if not reached[f]:
                reached[f] = True
                queue.append(f)

    for i in fire:
        fired(i)
    while queue:
        f = queue.pop()
        for i in r.needs[f]:
            missing[i] -= 1
            if missing[i] == 0:
                fired(i)
    return reached


def restate(task: T.GroundTask, domain: M.Domain, old: M.Problem, new: M.Problem
            ) -> T.GroundTask | None:
    """``task`` (grounded from ``domain`` and ``old``) with the initial
    state, goal and metric of ``new``, or None when the old actions may not
    be those of ``new`` (see the module docstring: then ground ``new``)."""
    if (old.timed_init or new.timed_init or domain.derived or task.timed is not None
            or task.derived is not None):
        return None
    if {(o.name, o.types) for o in old.objects} != {(o.name, o.types) for o in new.objects}:
        return None
    c_old, c_new = build_context(domain, old), build_context(domain, new)
    if c_new.objects.objects != task.objects or c_old.static_true != c_new.static_true:
        return None
    if c_old.static_values.keys() != c_new.static_values.keys() or any(
            not _same(v, c_old.static_values[k]) for k, v in c_new.static_values.items()):
        return None
    fact_id = {k: i for i, k in enumerate(task.facts)}
    fluent_id = {k: i for i, k in enumerate(task.fluents)}
    r = _relaxed(task)
    reachable = can_reach(task)
    init = np.zeros(task.num_facts, dtype=bool)
    for k in c_new.init_facts:
        i = fact_id.get(k)
        if i is None or not reachable[i]:
            return None
        init[i] = True
    values = np.full(task.num_fluents, math.nan)
    for k, v in c_new.fluent_init.items():
        j = fluent_id.get(k)
        if j is None:
            return None
        values[j] = v
    try:
        alts = dnf(instantiate(nnf(new.goal), {}, c_new), 10_000)
        metric_lin = (None if new.metric is None else
                      linearize(new.metric.expr, resolver({}, ()), c_new.static_value))
    except (DNFTooLarge, Exception):   # noqa: BLE001 - the grounder reports it properly
        return None
    num = Numbering(list(task.facts), list(task.fluents), set())
    try:
        goal = tuple(num.condition(a, fold_neg=False) for a in alts)
        metric = None if metric_lin is None else T.Metric(
            new.metric.sense, num.lin(metric_lin), f"({new.metric.sense} {metric_lin.text})")
    except KeyError:                   # a goal fact or fluent the old task does not number
        return None
    reached = relaxed_reachable(task, init)
    if not goal or not any(bool(reached[g.pos].all()) and not bool(
            (init[g.neg] & ~r.deletable[g.neg]).any()) for g in goal):
        return None
    keep_for_replans(task)
    # the same actions tuple: the restated task reads the same tables
    return dataclasses.replace(task, problem_name=new.name, init=T.readonly(init),
                               init_values=T.readonly(values), goal=goal, metric=metric)


def _same(a: float, b: float) -> bool:
    return a == b or (a != a and b != b)
