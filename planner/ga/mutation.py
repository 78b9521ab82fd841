"""Mutation operators: ``mut_*(g, *, rng, enc, **p) -> g2``.

``g`` is a population matrix int32[n, L]; each row is mutated with
probability ``rate`` (one mutation per chosen row); a new array is returned.
The paper's four, for task and agent genes alike:

- :func:`mut_swap` swaps two genes (any two positions);
- :func:`mut_replace` replaces an active gene by another of its kind;
- :func:`mut_shrink` makes an active gene inactive;
- :func:`mut_growth` makes an inactive gene active (random agent or task).

Informed operators (``operators="informed"``) read what the fitness found
about the row (its first failing step, its final state):

- :func:`mut_insert_achiever` inserts, before the first failing step, a task
  that achieves the missing fact (or, when every step applies, one that
  achieves an unsatisfied goal atom at the end of its agent's plan): the
  case study's "GA generates Task 2 before Task 3";
- :func:`mut_drop_failing` makes the first failing task gene inactive.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.ga import kernel
from planner.ga.encoding import Encoding
from planner.ga.init import random_genes


def _chosen(n: int, rate: float, rng: np.random.Generator) -> np.ndarray:
    return np.nonzero(rng.random(n) < rate)[0]


def _random_position(mask: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """One random True column per row of ``mask``; returns (has_any, column)."""
    score = np.where(mask, rng.random(mask.shape) + 1.0, 0.0)
    return mask.any(axis=1), score.argmax(axis=1)


def mut_swap(g: np.ndarray, *, rng: np.random.Generator, enc: Encoding,
             rate: float) -> np.ndarray:
    """Swap two genes of each chosen row (the multiset of genes is kept)."""
    out = np.array(g, copy=True)
    rows = _chosen(len(out), rate, rng)
    L = out.shape[1]
    if L < 2 or len(rows) == 0:
        return out
    i = rng.integers(0, L, size=len(rows))
    j = (i + rng.integers(1, L, size=len(rows))) % L
    gi = out[rows, i].copy()
    out[rows, i] = out[rows, j]
    out[rows, j] = gi
    return out


def mut_replace(g: np.ndarray, *, rng: np.random.Generator, enc: Encoding,
                rate: float) -> np.ndarray:
    """Replace one active gene of each chosen row: an agent gene by a random
    agent gene, a task gene by a random task gene."""
    out = np.array(g, copy=True)
    rows = _chosen(len(out), rate, rng)
    if len(rows) == 0:
        return out
    has, col = _random_position(out[rows] > 0, rng)
    rows, col = rows[has], col[has]
    old = out[rows, col]
    agent = old <= enc.n_agents
    new_agent = rng.integers(1, enc.n_agents + 1, size=len(rows))
    new_task = enc.n_agents + 1 + rng.integers(0, max(enc.n_tasks, 1), size=len(rows))
    out[rows, col] = np.where(agent, new_agent, new_task)
    return out


def mut_shrink(g: np.ndarray, *, rng: np.random.Generator, enc: Encoding,
               rate: float) -> np.ndarray:
    """Make one active gene of each chosen row inactive."""
    out = np.array(g, copy=True)
    rows = _chosen(len(out), rate, rng)
    if len(rows) == 0:
        return out
    has, col = _random_position(out[rows] > 0, rng)
    out[rows[has], col[has]] = 0
    return out


def mut_growth(g: np.ndarray, *, rng: np.random.Generator, enc: Encoding, rate: float,
               agent_gene_rate: float = 0.15) -> np.ndarray:
    """Make one inactive gene of each chosen row a random active gene."""
    out = np.array(g, copy=True)
    rows = _chosen(len(out), rate, rng)
    if len(rows) == 0:
        return out
    has, col = _random_position(out[rows] == 0, rng)
    rows, col = rows[has], col[has]
    out[rows, col] = random_genes(enc, (len(rows),), rng=rng, agent_gene_rate=agent_gene_rate)
    return out


# ------------------------------------------------------------- informed

@dataclass(frozen=True, eq=False)
class Achievers:
    """CSR tables: the grounded actions that add (``add_*``) or delete
    (``del_*``) each fact, at start or at end; ``goal_pos/goal_neg`` the
    first goal alternative's facts."""

    add_ptr: np.ndarray
    add_idx: np.ndarray
    del_ptr: np.ndarray
    del_idx: np.ndarray
    goal_pos: np.ndarray
    goal_neg: np.ndarray

    def adders(self, f: int) -> np.ndarray:
        return self.add_idx[self.add_ptr[f]:self.add_ptr[f + 1]]

    def deleters(self, f: int) -> np.ndarray:
        return self.del_idx[self.del_ptr[f]:self.del_ptr[f + 1]]


def _csr(table: np.ndarray, F: int) -> tuple[np.ndarray, np.ndarray]:
    A = table.shape[0]
    flat = table.reshape(A, -1)
    a_idx = np.repeat(np.arange(A, dtype=np.int32), flat.shape[1])
    f_idx = flat.ravel()
    keep = f_idx >= 0
    pairs = np.unique(np.stack([f_idx[keep], a_idx[keep]], axis=1), axis=0)
    ptr = np.zeros(F + 1, dtype=np.int64)
    np.add.at(ptr, pairs[:, 0] + 1, 1)
    return np.cumsum(ptr), pairs[:, 1].astype(np.int32)


def build_achievers(compiled, goal) -> Achievers:
    """Achiever tables of a compiled task (``goal`` = GroundTask.goal)."""
    F = compiled.num_facts
    ap, ai = _csr(compiled.add, F)
    dp, di = _csr(compiled.delete, F)
    g0 = goal[0] if goal else None
    empty = np.zeros(0, dtype=np.int32)
    return Achievers(ap, ai, dp, di, g0.pos if g0 is not None else empty,
                     g0.neg if g0 is not None else empty)


def _insert(row: np.ndarray, pos: int, genes: list[int]) -> np.ndarray | None:
    """``row`` with ``genes`` inserted before ``pos``, consuming as many
    inactive genes (nearest after ``pos`` first); None if too few."""
    k = len(genes)
    zeros = np.nonzero(row == 0)[0]
    if len(zeros) < k:
        return None
    after = zeros[zeros >= pos][:k]
    before = zeros[zeros < pos][::-1][:k - len(after)]
    drop = set(after.tolist()) | set(before.tolist())
    pos -= len(before)
    kept = [int(x) for i, x in enumerate(row.tolist()) if i not in drop]
    return np.asarray(kept[:pos] + genes + kept[pos:], dtype=row.dtype)


def _segment_agents(row: np.ndarray, n_agents: int) -> np.ndarray:
    """The agent whose segment each position belongs to (-1 before the first)."""
    is_agent = (row >= 1) & (row <= n_agents)
    marks = np.where(is_agent, row - 1, -1)
    idx = np.where(is_agent, np.arange(len(row)), -1)
    last = np.maximum.accumulate(idx)
    return np.where(last >= 0, marks[np.maximum(last, 0)], -1)


def _achiever_genes(enc: Encoding, cands: np.ndarray, seg_agent: int,
                    rng: np.random.Generator) -> list[int]:
    own = cands[(enc.action_agent[cands] == seg_agent) | (enc.action_agent[cands] < 0)]
    if len(own):
        a = int(rng.choice(own))
        return [enc.task_gene(int(enc.action_task[a]))]
    a = int(rng.choice(cands))
    ag = int(enc.action_agent[a])
    genes = [enc.agent_gene(ag), enc.task_gene(int(enc.action_task[a]))]
    if seg_agent >= 0:
        genes.append(enc.agent_gene(seg_agent))
    return genes


def insert_achiever_row(row: np.ndarray, fail: np.ndarray, final_facts: np.ndarray, *,
                        rng: np.random.Generator, enc: Encoding,
                        ach: Achievers) -> np.ndarray:
    """One informed repair of one chromosome (see :func:`mut_insert_achiever`)."""
    pos, kind, fact, agent = (int(x) for x in fail)
    if pos >= 0:
        if kind in (kernel.F_MISSING, kernel.F_PRESENT):
            cands = ach.adders(fact) if kind == kernel.F_MISSING else ach.deleters(fact)
            if len(cands):
                genes = _achiever_genes(enc, cands, agent, rng)
                new = _insert(row, pos, genes)
                if new is not None:
                    return new
        out = row.copy()
        out[pos] = 0
        return out
    missing = ach.goal_pos[~final_facts[ach.goal_pos]]
    present = ach.goal_neg[final_facts[ach.goal_neg]]
    options = [(int(f), True) for f in missing] + [(int(f), False) for f in present]
    if not options:
        return row.copy()
    f, need_add = options[int(rng.integers(len(options)))]
    cands = ach.adders(f) if need_add else ach.deleters(f)
    if len(cands) == 0:
        return row.copy()
    a = int(rng.choice(cands))
    ag = int(enc.action_agent[a])
    seg = _segment_agents(row, enc.n_agents)
    if ag < 0:
        present_agents = np.unique(seg[(row > 0) & (seg >= 0)])
        ag = int(rng.choice(present_agents)) if len(present_agents) else 0
    gene = enc.task_gene(int(enc.action_task[a]))
    mine = np.nonzero((seg == ag) & (row > 0))[0]
    if len(mine):
        new = _insert(row, int(mine[-1]) + 1, [gene])
    else:
        active = np.nonzero(row > 0)[0]
        at = int(active[-1]) + 1 if len(active) else 0
        new = _insert(row, at, [enc.agent_gene(ag), gene])
    return new if new is not None else row.copy()


def mut_insert_achiever(g: np.ndarray, *, rng: np.random.Generator, enc: Encoding,
                        rate: float, fail: np.ndarray, final_facts: np.ndarray,
                        achievers: Achievers) -> np.ndarray:
    """Informed growth, for each chosen row of ``g``.

    ``fail`` (int32[n, 4]) and ``final_facts`` (bool[n, F]) are the
    fitness's findings for the rows of ``g``.  If a step fails on a fact, a
    random achiever of that fact (one the step's agent can do, if any; else
    another agent's, wrapped in agent genes so the failing agent's plan
    resumes after it) is inserted before it; a step failing otherwise
    (numeric, unbound) is made inactive.  If no step fails, an achiever of a
    random unsatisfied goal atom is appended to its agent's plan.
    Inactive genes are consumed, so the length is kept; a row with too few
    is left unchanged.
    """
    out = np.array(g, copy=True)
    for r in _chosen(len(out), rate, rng):
        out[r] = insert_achiever_row(out[r], fail[r], final_facts[r], rng=rng, enc=enc,
                                     ach=achievers)
    return out


def mut_drop_failing(g: np.ndarray, *, rng: np.random.Generator, enc: Encoding,
                     rate: float, fail: np.ndarray) -> np.ndarray:
    """Make the first failing task gene of each chosen row inactive
    (a targeted shrink)."""
    out = np.array(g, copy=True)
    rows = _chosen(len(out), rate, rng)
    pos = fail[rows, 0]
    keep = pos >= 0
    out[rows[keep], pos[keep]] = 0
    return out
