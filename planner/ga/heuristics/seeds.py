"""Seed chromosomes from given plans: the warm start of a re-plan.

A re-plan (``planner replan``) starts its search from the old plan's
remaining steps: they are written as a chromosome (an agent gene whenever the
agent changes, then the step's task gene, as :mod:`planner.ga.heuristics.construct`
writes its constructions) and completed by the constructor
(:func:`repairs`: :func:`planner.ga.heuristics.construct.constructed` with the steps
as prefix: those that still apply, then achiever chains for the goal atoms
missing); the informed repairs of the search fix what is left.  The seeds
and their completions are evaluated before the rest of the first
population is built (:func:`planner.ga.evolve`): when one is valid, the
first plan is told at once, and a run that stops at its first valid plan
builds nothing more; else they take the first rows of a population whose
constructed rows start from nothing.  Steps are named by
``(name, args)`` (the ga layer knows no plan files); a step the task does
not ground (an action of a lost vehicle, say) is left out.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from planner.ga.encoding import Encoding
from planner.ga.heuristics.construct import constructed
from planner.grounding.task import GroundTask

#: a step of a seed plan: (action name, arguments), lower-case
Step = tuple[str, tuple[str, ...]]


def seed_actions(task: GroundTask, steps: Sequence[Step]) -> list[int]:
    """The grounded actions of ``steps`` (the first variant of each; a step
    the task does not ground is left out)."""
    index = task.action_index()
    out = []
    for key in steps:
        found = index.get((key[0].lower(), tuple(a.lower() for a in key[1])))
        if found:
            out.append(found[0])
    return out


def seed_chromosome(task: GroundTask, enc: Encoding, steps: Sequence[Step]
                    ) -> tuple[list[int], np.ndarray]:
    """The actions of ``steps`` and their genes in order."""
    actions = seed_actions(task, steps)
    return actions, enc.chromosome(actions)


def seed_rows(chromosomes: Sequence[np.ndarray], inactive: int) -> np.ndarray:
    """The chromosomes as a population int32[n, longest + ``inactive``]."""
    width = max([len(c) for c in chromosomes] + [1]) + inactive
    out = np.zeros((len(chromosomes), width), dtype=np.int32)
    for i, c in enumerate(chromosomes):
        out[i, :len(c)] = c
    return out


#: completions per seed: the construction's noise (which achiever and vehicle
#: it tries) can leave the new goals unreached by one, and three cost little
#: (docs/tuning.md#seed-completions-seedsrepairs)
REPAIRS = 3


def repairs(model, seeds: Sequence[tuple[list[int], np.ndarray]], *,
            rng: np.random.Generator) -> list[np.ndarray]:
    """Each seed completed :data:`REPAIRS` times by the constructor
    (:func:`planner.ga.heuristics.construct.constructed` with the seed's actions as
    prefix: the steps that still apply, then achiever chains for the goal
    atoms missing), drawing from a child of ``rng``; none for a task without
    positive goal atoms."""
    task = model.task
    if not seeds or not task.goal or not len(task.goal[0].pos):
        return []
    return constructed(model.compiled, model.encoding, task.goal[0].pos,
                       REPAIRS * len(seeds), rng=_child(rng),
                       prefixes=[list(s[0]) for s in seeds],
                       task=task if model.ext is not None else None,
                       snap=task, eps=model.eps)


def _child(rng: np.random.Generator) -> np.random.Generator:
    try:
        return rng.spawn(1)[0]
    except (AttributeError, TypeError, ValueError):   # a generator without a seed sequence
        return np.random.default_rng(rng.integers(2 ** 63))


def place_seeds(pop: np.ndarray, rows: Sequence[np.ndarray], copies: int,
                inactive: int) -> np.ndarray:
    """``pop`` with its first rows replaced by ``copies`` copies of each seed
    (at most half the population), widened to the longest seed plus
    ``inactive`` genes.  Draws no random number."""
    n = pop.shape[0]
    todo = [r for r in rows for _ in range(max(1, copies))][:max(1, n // 2)]
    if not todo:
        return pop
    width = max(pop.shape[1], max(len(r) for r in todo) + inactive)
    out = np.pad(pop, ((0, 0), (0, width - pop.shape[1]))) if width > pop.shape[1] else pop.copy()
    for i, r in enumerate(todo):
        out[i] = 0
        out[i, :len(r)] = r
    return out
