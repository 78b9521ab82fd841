"""Pareto fronts in numpy: non-dominated sorting, crowding, hypervolume.

NSGA-II's two measures (Deb et al. 2002), vectorised for the population
sizes of this planner (a few hundred points): the dominance relation is
one boolean matrix and the fronts are peeled from it, which at population
200 is far cheaper than one kernel evaluation (no library needed).  All
objectives are minimised.  :func:`order` turns (feasibility, rank,
crowding) into one ranking that the paper's rank selection can use as a
cost, so the multi-objective search changes selection only.
"""

from __future__ import annotations

import numpy as np


#: significant digits an objective value keeps (:func:`snap`)
DIGITS = 12

#: an objective's range narrower than this is taken as flat (a scale, not a
#: divisor of zero, when every point of a front agrees on it)
MIN_SPAN = 1e-9


def snap(F: np.ndarray, digits: int = DIGITS) -> np.ndarray:
    """``F`` rounded to ``digits`` significant digits: one plan's energy
    summed in another order differs in its last bits, and those copies
    would count as two non-dominated points, or a plan as not equalling its
    copy (see docs/tuning.md#pareto-values-snapping-and-ranking)."""
    F = np.asarray(F, dtype=np.float64)
    ok = np.isfinite(F) & (F != 0)
    x = np.where(ok, F, 1.0)
    q = 10.0 ** (np.floor(np.log10(np.abs(x))) - (digits - 1))
    return np.where(ok, np.round(x / q) * q, F)


def dominates(F: np.ndarray) -> np.ndarray:
    """bool[n, n]: ``D[i, j]`` when point i dominates point j (no worse in
    every objective, better in one)."""
    F = np.asarray(F, dtype=np.float64)
    le = (F[:, None, :] <= F[None, :, :]).all(axis=2)
    lt = (F[:, None, :] < F[None, :, :]).any(axis=2)
    return le & lt


def fronts(F: np.ndarray) -> np.ndarray:
    """int64[n]: the non-dominated rank of every point (0 = the Pareto front
    of the set, 1 = the front once rank 0 is removed, ...)."""
    F = np.asarray(F, dtype=np.float64)
    n = len(F)
    rank = np.full(n, -1, dtype=np.int64)
    if n == 0:
        return rank
    D = dominates(F)
    count = D.sum(axis=0)          # how many points dominate each one
    r = 0
    current = np.nonzero(count == 0)[0]
    while len(current):
        rank[current] = r
        count = count - D[current].sum(axis=0)
        count[rank >= 0] = -1      # done points never come back
        current = np.nonzero(count == 0)[0]
        r += 1
    return rank


def non_dominated(F: np.ndarray) -> np.ndarray:
    """bool[n]: the points no other point dominates."""
    F = np.asarray(F, dtype=np.float64)
    return ~dominates(F).any(axis=0) if len(F) else np.zeros(0, dtype=bool)


def crowding(F: np.ndarray, rank: np.ndarray) -> np.ndarray:
    """float64[n]: NSGA-II's crowding distance of every point within its
    front (the extremes of each objective are infinite): the sum over the
    objectives of the normalised gap between a point's two neighbours."""
    F = np.asarray(F, dtype=np.float64)
    n, m = F.shape
    out = np.zeros(n)
    for r in np.unique(rank):
        idx = np.nonzero(rank == r)[0]
        if len(idx) <= 2:
            out[idx] = np.inf
            continue
        sub = F[idx]
        order = np.argsort(sub, axis=0, kind="stable")          # [k, m]
        sorted_f = np.take_along_axis(sub, order, axis=0)
        span = sorted_f[-1] - sorted_f[0]
        span[span <= 0] = 1.0
        gap = np.zeros_like(sorted_f)
        gap[1:-1] = (sorted_f[2:] - sorted_f[:-2]) / span
        gap[0] = gap[-1] = np.inf
        d = np.zeros_like(sorted_f)
        np.put_along_axis(d, order, gap, axis=0)
        out[idx] = d.sum(axis=1)
    return out


def order(F: np.ndarray, feasible: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """float64[n]: a selection cost (lower is better) ranking the feasible
    points by (non-dominated rank, larger crowding distance), every
    infeasible one after them by its scalar ``cost`` (Deb's constrained
    domination: a valid plan beats an invalid one, and among invalid ones
    the fewer penalties).  The feasible points that repeat an objective
    vector come after the distinct ones (copies of one plan would otherwise
    crowd the top ranks), before the infeasible ones (ranked after them,
    the population lost its valid plans:
    docs/tuning.md#pareto-values-snapping-and-ranking).  The values are
    positions 0..n-1, deterministic."""
    F = np.asarray(F, dtype=np.float64)
    n = len(cost)
    ok = np.asarray(feasible, dtype=bool)
    first = np.zeros(n, dtype=bool)
    idx = np.nonzero(ok)[0]
    if len(idx):
        _, u = np.unique(F[idx], axis=0, return_index=True)
        first[idx[u]] = True
    group = np.where(first, 0, np.where(ok, 1, 2))
    rank = np.zeros(n, dtype=np.int64)
    crowd = np.zeros(n)
    for g in (first, ok & ~first):
        sub = np.nonzero(g)[0]
        if len(sub):
            rank[sub] = fronts(F[sub])
            crowd[sub] = crowding(F[sub], rank[sub])
    # lexsort: last key first; feasible ones by (rank, -crowding), the rest by cost
    sec = np.where(ok, -crowd, np.asarray(cost, dtype=np.float64))
    pos = np.lexsort((np.arange(n), sec, rank, group))
    out = np.empty(n)
    out[pos] = np.arange(n, dtype=np.float64)
    return out


def thin(F: np.ndarray, k: int) -> np.ndarray:
    """Indices of at most ``k`` points of one front, spread out: the points
    with the smallest crowding distance are dropped one at a time (their
    neighbours' distances recomputed), so the extremes always stay."""
    keep = np.arange(len(F))
    while len(keep) > k:
        d = crowding(F[keep], np.zeros(len(keep), dtype=np.int64))
        keep = np.delete(keep, int(np.argmin(d)))
    return keep


def hypervolume(F: np.ndarray, ref: np.ndarray) -> float:
    """The volume dominated by the points ``F`` (2 or 3 objectives) and
    bounded by the reference point ``ref``; points not strictly better than
    ``ref`` in every objective add nothing.  2-D: a sweep; 3-D: slices along
    the third objective, each a 2-D hypervolume."""
    F = np.asarray(F, dtype=np.float64).reshape(-1, len(ref))
    ref = np.asarray(ref, dtype=np.float64)
    F = F[(F < ref).all(axis=1)]
    if len(F) == 0:
        return 0.0
    if F.shape[1] == 2:
        F = F[np.lexsort((F[:, 1], F[:, 0]))]
        best = np.minimum.accumulate(F[:, 1])
        prev = np.concatenate([[ref[1]], best[:-1]])
        return float(((ref[0] - F[:, 0]) * np.maximum(prev - best, 0.0)).sum())
    if F.shape[1] == 3:
        z = np.unique(F[:, 2])
        bounds = np.append(z, ref[2])
        return float(sum(hypervolume(F[F[:, 2] <= z[i], :2], ref[:2]) * (bounds[i + 1] - z[i])
                         for i in range(len(z))))
    raise ValueError("hypervolume: 2 or 3 objectives")
