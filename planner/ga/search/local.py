"""Local search on one chromosome: the polishing step of the genetic planner.

The GA finds a feasible plan early and then improves it slowly: a plan that
makes a detour (``goto a b``, ``goto b c`` where ``goto a c`` would do) or
carries a step that does nothing for the goal costs makespan, but no single
random mutation removes it without breaking the plan.  :func:`polish` is a
best-improvement hill climb over small, plan-preserving edits (the *climb
moves*), evaluated all at once with the fitness kernel (one population of
neighbours per round, each walked from the chromosome's recorded state
before its first edited gene: :func:`planner.ga.sim.fitness.evaluate_near`)::

    x <- the chromosome (inactive genes dropped)
    repeat until no neighbour is better (or budget.rounds):
        neighbours(x) = the candidates of every climb move:
            drop      one gene (a redundant step), or two consecutive
                      task genes of one agent (there and back)
            retarget  a task gene -> a task of its schema and agent whose
                      arguments differ in one place (Encoding.retargets)
            cut       drop a task gene and re-aim the agent's next one,
                      where the dropped step fed it (a detour)
            reorder   swap two consecutive task genes of one agent
            trade     two agents swap their whole plans (speeds differ)
            far_drop, far_cut: the same across the agent's other steps
        y <- the feasible neighbour of lowest cost
        if cost(y) < cost(x): x <- y else stop
    then up to budget.kicks rounds of *kick moves*: work handed to other
    agents (a block of tasks, one main task with the steps that use what it
    made, two main tasks at once), repaired; each group's cheapest starts
    climbed again; a round that improves nothing ends the polish

The kicks are what re-balance a plan among heterogeneous agents: the
makespan is the last agent's finish, and a local optimum of the climb is
usually an assignment in which that agent cannot shed a task without
another agent first shedding one of its own.

Only feasible neighbours are taken, and the cost is the GA's own (eq. 2-5),
so the result is never worse, by the GA's measure, than its input, and it
is a plan the fitness calls valid; the planner validates the scheduled plan
before reporting it in any case.  docs/tuning.md has the measurements
behind the move sets and budgets.

The climb moves and the climb are :mod:`planner.ga.search.climb`, the kick
moves and their repairs :mod:`planner.ga.search.kicks`; this module puts
them together (:class:`Moves`, :class:`Kick`, the budgets) and re-exports
their public names.  The polish lives in ``search``, not in ``heuristics``:
its repairs are the informed mutations of :mod:`planner.ga.search.mutation`.
"""

from __future__ import annotations

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from planner.ga.search.climb import (CHUNK_CELLS, CLEANUP, CLIMB, FAR, KINDS, Budget,
                                     Candidates, ClimbMove, Latch, Steps, Tables, active,
                                     climb, cut, drop, far_cut, far_drop, neighbours, reorder,
                                     retarget, trade)
from planner.ga.search.kicks import (BLOCK_REPAIR, MAX_BLOCKS, SETTLE, KickMove, Repair,
                                     _ranked, _stack, assignments, block, critical_agents,
                                     pair, paired, reassigned, transfer, transferred)
from planner.ga.sim.fitness import Fitness, FitnessModel, evaluate
from planner.ga.sim.rules import SCORE_TOLERANCE

__all__ = ["BLOCK_REPAIR", "CHUNK_CELLS", "CLEANUP", "CLIMB", "FAR", "KINDS", "LONG",
           "MAX_BLOCKS", "SETTLE", "SHORT", "STANDARD", "STRUCTURAL", "Budget", "Candidates",
           "ClimbMove", "Kick", "KickMove", "Moves", "Repair", "Steps", "Tables", "assignments",
           "block", "critical_agents", "cut", "drop", "far_cut", "far_drop", "neighbours",
           "pair", "paired", "polish", "reassigned", "reorder", "retarget", "trade",
           "transfer", "transferred"]


SHORT = Budget(kicks=3, width=3)      # the memetic polish and the extra final starts
LONG = Budget(kicks=6, width=2, cleaned=4)    # the final polish of the best individual


# ------------------------------------------------------------------- polish

@dataclass(frozen=True)
class Kick:
    """One group of kick starts: the candidates of ``moves`` pooled, the
    budget's ``width`` cheapest feasible ones climbed by ``climb``.  With
    ``split``, those that take work off a critical agent
    (:func:`critical_agents`: only that cuts the makespan) and the others
    (they lower the other agents' finish times, which the cost counts too,
    and free an agent for the next move off the critical one) are two
    groups."""

    moves: tuple[KickMove, ...]
    climb: tuple[ClimbMove, ...] = CLIMB
    split: bool = False


@dataclass(frozen=True)
class Moves:
    """What :func:`polish` tries: a climb by ``climb``, then rounds of
    ``kicks``.  ``cleanup`` (None: starts ranked by their repaired cost):
    each group keeps one start per new assignment of the main tasks
    (:func:`assignments`; most repaired rows are the plan again, or it with
    a status step moved, and would fill the width), cleans the
    ``budget.cleaned`` cheapest up by a climb with these moves and ranks them by
    the cleaned cost (repaired transfers carry detours that hide the good
    ones)."""

    climb: tuple[ClimbMove, ...] = CLIMB
    kicks: tuple[Kick, ...] = (Kick((block, transfer)),)
    cleanup: tuple[ClimbMove, ...] | None = None


STANDARD = Moves()
# the final polish of the best individual: detour cuts across other steps
# after transfers, transfers split by critical donors, pairs, cleaned starts
STRUCTURAL = Moves(kicks=(Kick((block,)), Kick((transfer,), FAR, split=True), Kick((pair,), FAR)),
                   cleanup=CLEANUP)


_MEMO_GENES = 4_000_000   # genes a shared memo's keys hold at most (then it starts afresh)


@dataclass(frozen=True, eq=False)
class _Climbs:
    """What the climbs of one :func:`polish` share: its model and budget,
    where climbs end (``memo``), its clock (``late``) and its look-ups
    (``tables``)."""

    model: FitnessModel
    budget: Budget
    memo: dict
    late: Latch
    tables: Tables

    def run(self, x: np.ndarray, fx: Fitness | None,
            moves: tuple[ClimbMove, ...]) -> tuple[np.ndarray, Fitness]:
        """:func:`~planner.ga.search.climb.climb` from ``x``, its individuals
        spent on the latch (``fx`` None: ``x`` evaluated first, spent after
        the climb's)."""
        y, fy, _ = climb(self.model, x, evaluate(self.model, x[None, :]) if fx is None else fx,
                         moves, self.budget, self.memo, self.late, self.tables)
        if fx is None:
            self.late.spend(1)
        return y, fy


def polish(model: FitnessModel, chromosome: np.ndarray, *,
           rng: np.random.Generator | None = None, moves: Moves = STANDARD,
           budget: Budget = SHORT,
           out_of_time: Callable[[], bool] | None = None,
           memo: dict | None = None,
           seen: Callable[[np.ndarray], None] | None = None,
           allowance: int | None = None,
           on_spend: Callable[[int], None] | None = None
           ) -> tuple[np.ndarray, Fitness, int]:
    """Hill-climb ``chromosome`` (int32[L]) by ``moves.climb``, then up to
    ``budget.kicks`` times make the kick groups' starts from it and climb
    from each group's ``budget.width`` cheapest, keeping any that ends
    cheaper; a round that improves nothing ends the polish.

    Returns the improved chromosome (active genes only), its fitness (one
    row) and the number of individuals evaluated.  A chromosome that is not
    feasible is returned as it is (compacted): polishing is for plans.
    ``rng`` breaks the repairs' ties (the GA passes its own generator; None:
    a fixed seed, so that a direct call is repeatable).  ``out_of_time`` is
    polled between climb rounds, kick moves and climbs: once it says True,
    the best chromosome so far is returned, without polling again.
    ``memo``: where climbs end (see :func:`~planner.ga.search.climb.climb`),
    shared by the polishes of one run (a climb is a function of its start,
    its moves and the budget's rounds and batch); None: this polish's own.
    ``seen`` is called with every feasible climb's end, kept or not: the
    Pareto search collects them, as a plan this weighting rejects may be a
    trade-off of the front.  ``allowance``: the individuals this polish may
    simulate (None: no bound but the budget's counts); it stops at the first
    poll past them (so it may go over by one neighbourhood or kick move),
    with the best so far.  ``on_spend`` is told the running count of
    individuals simulated (a progress display).  The climb moves' look-ups
    (:class:`~planner.ga.search.climb.Tables`) are this polish's own, shared
    by its neighbourhoods.
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    # every individual simulated is spent on the latch, which ends the polish
    # at the allowance (the climbs spend theirs as they go)
    late = Latch(out_of_time, allowance, on_spend)
    x = active(np.asarray(chromosome, dtype=np.int32))
    fx = evaluate(model, x[None, :])
    late.spend(1)
    if not bool(fx.feasible[0]) or len(x) == 0:
        return x, fx, late.spent
    memo = {} if memo is None else memo
    if len(memo) * max(len(x), 1) > _MEMO_GENES:
        memo.clear()
    climbs = _Climbs(model, budget, memo, late, Tables(model))
    x, fx = climbs.run(x, fx, moves.climb)
    if seen is not None:
        seen(x)
    for _ in range(budget.kicks):
        groups = _kick_groups(model, x, moves.kicks, rng, late)
        if not groups:
            break
        improved = False
        for cand, climb_moves in groups:
            cand = np.ascontiguousarray(cand, dtype=np.int32)
            feasible, cost = _ranked(model, cand)
            late.spend(len(cand))
            ok = np.nonzero(feasible)[0]
            ok = ok[np.argsort(cost[ok], kind="stable")]
            if moves.cleanup is not None:
                ok = _cleaned_starts(climbs, x, cand, ok, moves.cleanup)
            for i in ok[:budget.width].tolist():
                if late():
                    return x, fx, late.spent
                y, fy = climbs.run(active(cand[i]), None, climb_moves)
                if seen is not None and bool(fy.feasible[0]):
                    seen(y)
                if float(fy.cost[0]) < float(fx.cost[0]) - SCORE_TOLERANCE:
                    x, fx, improved = y, fy, True
        if not improved or late():
            break
    return x, fx, late.spent


def _kick_groups(model: FitnessModel, x: np.ndarray, kicks: tuple[Kick, ...],
                 rng: np.random.Generator, late: Latch
                 ) -> list[tuple[np.ndarray, tuple[ClimbMove, ...]]]:
    """The non-empty groups of kick starts from ``x`` (all made from the
    same ``x``, before any is climbed) with their climb moves, the
    individuals simulated making them spent on ``late``; none once
    ``late()``."""
    groups = []
    for kick in kicks:
        made = []
        for move in kick.moves:
            if late():
                return []
            c = move(model, x, rng)
            late.spend(c.evals)
            if len(c.rows):
                made.append(c)
        if not made:
            continue
        rows = _stack([c.rows for c in made])
        if kick.split:
            focus = np.isin(np.concatenate([c.donors for c in made]),
                            critical_agents(model, x)).any(axis=1)
            groups += [(rows[m], kick.climb) for m in (focus, ~focus) if m.any()]
        else:
            groups.append((rows, kick.climb))
    return groups


def _cleaned_starts(climbs: _Climbs, x: np.ndarray, cand: np.ndarray, ok: np.ndarray,
                    cleanup: tuple[ClimbMove, ...]) -> np.ndarray:
    """The rows ``ok`` of ``cand`` (feasible, cheapest first) reduced to one
    per assignment of the main tasks other than ``x``'s, the ``budget.cleaned``
    cheapest cleaned up in place (a climb by ``cleanup``, its individuals
    spent on the latch) and ranked by their cleaned cost."""
    model, budget = climbs.model, climbs.budget
    seen = set(assignments(model, x[None, :]))
    keys = assignments(model, cand)
    keep = []
    for i in ok.tolist():
        if keys[i] not in seen:
            seen.add(keys[i])
            keep.append(i)
    ok = np.asarray(keep, dtype=np.int64)[:budget.cleaned]
    clean = []
    for i in ok.tolist():
        if climbs.late():
            return ok[:len(clean)][np.argsort(clean, kind="stable")]
        y, fy = climbs.run(active(cand[i]), None, cleanup)
        clean.append(float(fy.cost[0]))
        cand[i] = 0
        cand[i, :len(y)] = y
    return ok[np.argsort(clean, kind="stable")]
