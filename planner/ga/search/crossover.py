"""Crossover: ``cx_*(a, b, *, rng, **p) -> (a2, b2)`` over parent matrices.

``a`` and ``b`` are int32[m, L] (row i of ``a`` mates row i of ``b``); new
arrays are returned, the inputs are never changed.
"""

from __future__ import annotations

import numpy as np


def fix_first_agent(pop: np.ndarray, n_agents: int) -> np.ndarray:
    """The paper's fixing step: in every row where a task gene comes before
    the first agent gene, move that agent gene to the front (the genes before
    it shift right by one).  Rows that start (ignoring inactive genes) with
    an agent gene, or have no agent gene, are unchanged."""
    pop = np.asarray(pop)
    out = pop.copy()
    is_agent = (pop >= 1) & (pop <= n_agents)
    is_task = pop > n_agents
    has = is_agent.any(axis=1)
    first_agent = np.where(has, is_agent.argmax(axis=1), pop.shape[1])
    first_task = np.where(is_task.any(axis=1), is_task.argmax(axis=1), pop.shape[1])
    rows = np.nonzero(has & (first_task < first_agent))[0]
    if len(rows) == 0:
        return out
    L = pop.shape[1]
    col = np.arange(L)[None, :]
    fa = first_agent[rows][:, None]
    # new[j] = old[j-1] for 1 <= j <= fa, new[0] = old[fa], rest unchanged
    src = np.where(col == 0, fa, np.where(col <= fa, col - 1, col))
    out[rows] = np.take_along_axis(pop[rows], src, axis=1)
    return out


def cx_one_point(a: np.ndarray, b: np.ndarray, *, rng: np.random.Generator,
                 rate: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Single-point crossover (the paper's best): a cut ``C`` in ``[1, L-1]``
    per pair; child 1 = a[:C] + b[C:], child 2 = b[:C] + a[C:].  A pair is
    crossed with probability ``rate`` (else copied).  Lengths are kept."""
    a = np.asarray(a)
    b = np.asarray(b)
    m, L = a.shape
    if L < 2:
        return a.copy(), b.copy()
    cut = rng.integers(1, L, size=m)
    crossed = rng.random(m) < rate
    left = (np.arange(L)[None, :] < cut[:, None]) | ~crossed[:, None]
    return np.where(left, a, b), np.where(left, b, a)

