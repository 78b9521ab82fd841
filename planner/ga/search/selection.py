"""Selection operators: ``sel_*(cost, k, *, rng) -> int64[k]`` row indices.

Costs are minimised (the paper sorts ascending and minimises).
"""

from __future__ import annotations

import numpy as np


def ranks(cost: np.ndarray) -> np.ndarray:
    """Rank values: the best individual gets n, the worst 1 (ties broken by
    position, so the order is deterministic)."""
    order = np.argsort(cost, kind="stable")
    r = np.empty(len(cost), dtype=np.float64)
    r[order] = np.arange(len(cost), 0, -1, dtype=np.float64)
    return r


def sel_rank(cost: np.ndarray, k: int, *, rng: np.random.Generator) -> np.ndarray:
    """Rank selection (the paper's choice): ``k`` indices drawn with
    replacement with probability proportional to rank.  The best is only
    ``n`` times likelier than the worst, which keeps diversity."""
    r = ranks(np.asarray(cost))
    return rng.choice(len(r), size=k, replace=True, p=r / r.sum()).astype(np.int64)


def sel_elite(cost: np.ndarray, k: int, *, rng: np.random.Generator | None = None) -> np.ndarray:
    """The ``k`` best individuals (elitism), best first; deterministic."""
    return np.argsort(np.asarray(cost), kind="stable")[:k].astype(np.int64)


def sel_parent_groups(cost: np.ndarray, pairs: int, *,
                      rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Two equal groups of parents by rank selection ("mothers", "fathers"),
    as the paper mates them."""
    idx = sel_rank(cost, 2 * pairs, rng=rng)
    return idx[:pairs], idx[pairs:]
