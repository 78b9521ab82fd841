"""The achiever tables and the fitness's findings the informed operators read.

:class:`Achievers` (which grounded actions add and delete each fact, the
relaxed planning graph's levels, the goal; built once per fitness model by
:func:`achievers_of`) and :class:`Findings` (a row's first failing step and
its states): what :mod:`planner.ga.search.mutation`'s informed operators,
:mod:`planner.ga.search.repetition` and the kicks' repairs share.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np

from planner.ga.sim.compiled import actions_by_item
from planner.ga.sim.compiled22 import derived_sources, timed_adds
from planner.ga.sim.fitness import initial_durations


@dataclass(frozen=True, eq=False)
class Achievers:
    """CSR tables: the grounded actions that add (``add_*``) or delete
    (``del_*``) each fact, at start or at end; ``goal_pos/goal_neg`` the
    first goal alternative's facts; ``level`` the first layer of the relaxed
    planning graph (deletes, negative and numeric conditions ignored) in
    which each action applies, a large number if never."""

    add_ptr: np.ndarray
    add_idx: np.ndarray
    del_ptr: np.ndarray
    del_idx: np.ndarray
    goal_pos: np.ndarray
    goal_neg: np.ndarray
    level: np.ndarray  # int32[A], relaxed level of each action from the initial state
    duration: np.ndarray  # float64[A], each action's duration at the initial state
    # what :func:`mut_repeat` builds once per run (its simulation and estimates)
    memo: dict = field(default_factory=dict, repr=False)

    def adders(self, f: int) -> np.ndarray:
        return self.add_idx[self.add_ptr[f]:self.add_ptr[f + 1]]

    def deleters(self, f: int) -> np.ndarray:
        return self.del_idx[self.del_ptr[f]:self.del_ptr[f + 1]]


def _close_relaxed(reached: np.ndarray, task) -> None:
    """Add the derived facts whose rules' positive bodies hold (in place)."""
    dr = task.derived if task is not None else None
    if dr is None or not len(dr):
        return
    changed = True
    while changed:
        changed = False
        for r in range(len(dr.head)):
            h = dr.head[r]
            if not reached[h] and reached[dr.pos[dr.pos_start[r]:dr.pos_start[r + 1]]].all():
                reached[h] = changed = True


def relaxed_levels(compiled, task=None) -> np.ndarray:
    """int32[A]: the relaxed planning graph layer where each action first
    applies (deletes, negative and numeric conditions ignored; with ``task``,
    timed literals' adds reached from the start and derived facts through
    their rules)."""
    F = compiled.num_facts
    A = compiled.cond_pos.shape[0]
    pre = compiled.cond_pos.reshape(A, -1)
    adds = compiled.add.reshape(A, -1)
    reached = np.zeros(F + 1, dtype=bool)   # slot F stands for the -1 padding
    reached[:F] = compiled.init
    reached[F] = True
    if task is not None:
        reached[:F] |= timed_adds(task)
        _close_relaxed(reached, task)
    level = np.full(A, 1 << 20, dtype=np.int32)
    pre_i = np.where(pre < 0, F, pre)
    add_i = np.where(adds < 0, F, adds)
    for k in range(A + 1):
        ok = reached[pre_i].all(axis=1) & (level > k)
        new = ok & (level == 1 << 20)
        if not new.any():
            break
        level[new] = k
        before = reached.sum()
        reached[add_i[new].ravel()] = True
        _close_relaxed(reached, task)
        if reached.sum() == before and not (reached[pre_i].all(axis=1) & (level == 1 << 20)).any():
            break
    return level


def _through_rules(ptr: np.ndarray, idx: np.ndarray, other_ptr: np.ndarray,
                   other_idx: np.ndarray, sources) -> tuple[np.ndarray, np.ndarray]:
    """The CSR table (adders, say) with each derived fact's entries those of
    the basic facts its rules read: their adders where making them true
    helps, their deleters (``other_*``) where making them false does."""
    def row(f):
        if not sources[f]:
            return idx[ptr[f]:ptr[f + 1]]
        parts = [idx[ptr[g]:ptr[g + 1]] if up else other_idx[other_ptr[g]:other_ptr[g + 1]]
                 for g, up in sources[f]]
        return np.unique(np.concatenate(parts + [np.zeros(0, np.int32)]))
    rows = [row(f) for f in range(len(sources))]
    out = np.zeros(len(rows) + 1, dtype=np.int64)
    out[1:] = np.cumsum([len(r) for r in rows])
    flat = np.concatenate(rows).astype(np.int32) if rows else np.zeros(0, np.int32)
    return out, flat


def build_achievers(compiled, goal, task=None) -> Achievers:
    """Achiever tables of a compiled task (``goal`` = GroundTask.goal).
    With ``task`` (PDDL 2.2), a derived fact's achievers (and deleters) are
    those of the basic facts its rules need
    (:func:`planner.ga.sim.compiled22.derived_sources`); a fact only a timed
    literal adds has none: it is reached by waiting."""
    F = compiled.num_facts
    ap, ai = actions_by_item(compiled.add, F)
    dp, di = actions_by_item(compiled.delete, F)
    sources = derived_sources(task) if task is not None else None
    if sources is not None:
        ap, ai, dp, di = (*_through_rules(ap, ai, dp, di, sources),
                          *_through_rules(dp, di, ap, ai, sources))
    g0 = goal[0] if goal else None
    empty = np.zeros(0, dtype=np.int32)
    dur = np.ascontiguousarray(np.nan_to_num(initial_durations(compiled)), dtype=np.float64)
    return Achievers(ap, ai, dp, di, g0.pos if g0 is not None else empty,
                     g0.neg if g0 is not None else empty, relaxed_levels(compiled, task), dur)


#: the achiever tables of each fitness model (:func:`achievers_of`)
_ACHIEVERS: "weakref.WeakKeyDictionary[object, Achievers]" = weakref.WeakKeyDictionary()


def achievers_of(model) -> Achievers:
    """The achiever tables of a FitnessModel's task (:func:`build_achievers`,
    through the derived rules of a PDDL 2.2 task), built once per model: the
    run, its front and every kick's repair use the same."""
    ach = _ACHIEVERS.get(model)
    if ach is None:
        ach = build_achievers(model.compiled, model.task.goal,
                              model.task if model.ext is not None else None)
        _ACHIEVERS[model] = ach
    return ach


@dataclass(frozen=True, eq=False)
class Findings:
    """What the fitness found about the rows an informed operator varies:
    ``fail`` (int32[n, 4]: the first failing step, why, on which fact,
    its agent), ``final_facts`` (bool[n, F]: the state at the end) and
    ``fail_facts`` (bool[n, F]: the state where the first step failed;
    None: the final state stands for it)."""

    fail: np.ndarray
    final_facts: np.ndarray
    fail_facts: np.ndarray | None = None

    @classmethod
    def of(cls, fit) -> "Findings":
        """The findings of a :class:`~planner.ga.sim.fitness.Fitness`."""
        return cls(fit.fail, fit.final_facts, fit.fail_facts)
