"""The polish's kick moves: work handed to other agents, then repaired.

A *kick move* (``move(model, genes, rng) -> Candidates``) makes starts that
the climb cannot reach from a local optimum without first making the plan
worse: :func:`block` (a block of tasks to another agent), :func:`transfer`
(one main task, with the steps that use what it made), :func:`pair` (two
main tasks at once, off a critical agent).  The rows are repaired by the
informed mutations of :mod:`planner.ga.search.mutation`
(:func:`_settle`, :func:`_repair`), block by block (:func:`_chunks`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from planner.ga.search import achievers, mutation
from planner.ga.search.climb import CHUNK_CELLS, Candidates
from planner.ga.sim import kernel
from planner.ga.sim.fitness import FitnessModel, evaluate


@dataclass(frozen=True)
class Repair:
    """The repair of kicked chromosomes: ``rounds`` of re-evaluation and
    achiever insertion, ``room`` inactive genes added for the insertions."""

    rounds: int
    room: int



BLOCK_REPAIR = Repair(rounds=4, room=8)   # a block of tasks given to another agent
SETTLE = Repair(rounds=10, room=10)       # one or two main tasks moved


KickMove = Callable[[FitnessModel, np.ndarray, np.random.Generator], Candidates]


MAX_BLOCKS = 4096   # block kicks made at most (then a random sample of them)


def reassigned(model: FitnessModel, genes: np.ndarray, max_block: int = 4,
               rng: np.random.Generator | None = None) -> np.ndarray:
    """Chromosomes in which a block of up to ``max_block`` consecutive task
    genes of one agent is handed to another agent (appended as that agent's
    last tasks), the rest unchanged; they usually need repair (the other
    agent must first get there).  Past :data:`MAX_BLOCKS` (there are tasks
    x block sizes x agents, too many on large missions:
    docs/tuning.md#the-polishs-memory-and-time) a sample of that many, drawn
    with ``rng``."""
    enc = model.encoding
    seg = enc.segments(genes)
    task = enc.is_task_gene(genes) & (seg >= 0)
    L = len(genes)
    moves = []
    for j in np.nonzero(task)[0].tolist():
        for k in range(j, min(L, j + max_block)):
            if not enc.is_task_gene(genes[k]) or seg[k] != seg[j]:
                break
            moves += [(j, k, y) for y in range(enc.n_agents) if y != seg[j]]
    if len(moves) > MAX_BLOCKS:
        rng = rng if rng is not None else np.random.default_rng(0)
        keep = np.sort(rng.choice(len(moves), MAX_BLOCKS, replace=False))
        moves = [moves[i] for i in keep.tolist()]
    rows = [np.concatenate([genes[:j], genes[k + 1:], [enc.agent_gene(y)], genes[j:k + 1]])
            for j, k, y in moves]
    if not rows:
        return np.zeros((0, L + 1), dtype=np.int32)
    return np.ascontiguousarray(np.stack(rows), dtype=np.int32)


def _fact_mask(facts: list[np.ndarray], F: int) -> np.ndarray:
    """bool[len(facts), F]: row i marks the facts ``facts[i]``."""
    out = np.zeros((len(facts), F), dtype=bool)
    for i, fs in enumerate(facts):
        out[i, fs] = True
    return out


def _new_facts(model: FitnessModel, a: int) -> np.ndarray:
    """The facts action ``a`` adds that it does not delete and that are
    false initially: what only it (or another achiever) makes."""
    c = model.compiled
    adds, dels = c.add[a].ravel(), c.delete[a].ravel()
    new = np.setdiff1d(adds[adds >= 0], dels[dels >= 0])
    return new[~c.init[new]]


def _dependents(model: FitnessModel, seg: np.ndarray, act: np.ndarray, j: int) -> list[int]:
    """Positions of the later task genes of ``j``'s agent that need a fact
    only ``j``'s action makes: one it adds and neither deletes nor finds
    in the initial state (the survey's data, not the vehicle's free
    modem), so that a task moved to another agent takes them along (the
    data is sent by whoever took it).  ``seg``, ``act``: the chromosome's
    segments and actions (Encoding.segments, Encoding.actions)."""
    new = set(_new_facts(model, int(act[j])).tolist())
    out = []
    for k in range(j + 1, len(act)):
        if act[k] >= 0 and seg[k] == seg[j]:
            conds = model.compiled.cond_pos[act[k], 0]
            if new.intersection(conds[conds >= 0].tolist()):
                out.append(k)
    return out


def _main_positions(model: FitnessModel, act: np.ndarray) -> list[int]:
    """Positions of the *main tasks* (task genes whose action, bound to
    their segment's agent, adds a goal atom: the paper's main tasks are the
    goal) of a chromosome whose actions are ``act``."""
    goal = model.goal_mask[:model.compiled.num_facts]
    out = []
    for j in np.nonzero(act >= 0)[0].tolist():
        adds = model.compiled.add[act[j]].ravel()
        if goal[adds[adds >= 0]].any():
            out.append(j)
    return out


def assignments(model: FitnessModel, pop: np.ndarray) -> list[bytes]:
    """Which agent does which *main task* (a task gene whose action adds a
    goal atom: the paper's main tasks are the goal) in each row of ``pop``
    (int32[P, L]), as a key per row: plans with the same key are the same
    local optimum up to order and detours."""
    enc = model.encoding
    pop = np.atleast_2d(np.asarray(pop, dtype=np.int32))
    seg = enc.segments(pop)
    act = enc.actions(pop, seg)
    add = model.compiled.add.reshape(model.compiled.add.shape[0], -1)
    # a padded mask (its last entry false, for the -1 of no add) reads a task
    # without facts too, where no task gene is a main task
    F = model.compiled.num_facts
    goal = np.zeros(F + 1, dtype=bool)
    goal[:F] = model.goal_mask[:F]
    is_main = goal[np.where(add >= 0, add, F)].any(axis=1)
    main = (act >= 0) & is_main[np.maximum(act, 0)]
    code = np.where(main, pop.astype(np.int64) * (enc.n_agents + 1) + seg, -1)
    return [np.unique(r[r >= 0]).tobytes() for r in code]


def transferred(model: FitnessModel,
                genes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Chromosomes in which one *main task* (see :func:`assignments`) is
    taken from its agent and appended to another agent's plan, bound to
    that agent, with the donor's later steps that use what it made
    (:func:`_dependents`); the donor agent of each row; and the facts given
    away (bool[M, F], see :func:`_settle`).  The receiver is not yet where
    the task is, and other steps of the donor may miss it: :func:`_settle`
    repairs both.  Domain-independent: only the encoding's agent and task
    structure and the goal are read."""
    enc = model.encoding
    seg = enc.segments(genes)
    act = enc.actions(genes, seg)
    F = model.compiled.num_facts
    rows, donors, given = [], [], []
    for j in _main_positions(model, act):
        t = int(enc.task_of(genes[j]))
        deps = _dependents(model, seg, act, j)
        for y in range(enc.n_agents):
            if y != seg[j] and enc.bind[t, y] >= 0:
                take = [j] + [k for k in deps if enc.bind[enc.task_of(genes[k]), y] >= 0]
                keep = np.ones(len(genes), dtype=bool)
                keep[take] = False
                rows.append(np.concatenate([genes[keep], [enc.agent_gene(y)], genes[take]]))
                donors.append(int(seg[j]))
                given.append(_new_facts(model, int(act[j])))
    if not rows:
        return (np.zeros((0, len(genes) + 1), dtype=np.int32), np.zeros(0, dtype=np.int32),
                np.zeros((0, F), dtype=bool))
    return (np.ascontiguousarray(np.stack(rows), dtype=np.int32),
            np.asarray(donors, dtype=np.int32), _fact_mask(given, F))


def critical_agents(model: FitnessModel, genes: np.ndarray) -> list[int]:
    """The agents whose finish time is the makespan of ``genes`` (the
    fitness kernel's earliest-start schedule: only moving work off them can
    shorten it); every agent with a step when the task is not durative (no
    finish times to tell them apart)."""
    if not model.task.durative:
        enc = model.encoding
        seg = enc.segments(genes)
        return sorted(set(seg[enc.is_task_gene(genes) & (seg >= 0)].tolist()))
    f = evaluate(model, np.ascontiguousarray(genes, dtype=np.int32)[None, :])
    return [int(a) for a in np.nonzero(f.agent_end[0] >= float(f.makespan[0]) - 1e-6)[0]]


def paired(model: FitnessModel, genes: np.ndarray,
           critical: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Chromosomes in which two main tasks (see :func:`transferred`) move
    at once, their donor agents (int32[M, 2], -1 padded) and the facts
    given away (bool[M, F]): a main task of a critical agent goes to
    another agent and one of that agent's main tasks comes back (a trade),
    or two main tasks of a critical agent go to two different other agents.
    Each moved task is appended to its receiver's plan; :func:`_settle`
    repairs the rest.  These are the re-assignments a single transfer
    cannot reach without first making the plan worse (the receiver is
    already the busier agent)."""
    enc = model.encoding
    seg = enc.segments(genes)
    act = enc.actions(genes, seg)
    F = model.compiled.num_facts
    main = _main_positions(model, act)
    L = len(genes)
    rows, donors, given = [], [], []

    def can(j: int, y: int) -> bool:
        return enc.bind[enc.task_of(genes[j]), y] >= 0

    deps = {j: _dependents(model, seg, act, j) for j in main}
    news = {j: _new_facts(model, int(act[j])) for j in main}

    def moved(pairs: list[tuple[int, int]]) -> np.ndarray:
        keep = np.ones(L, dtype=bool)
        tail = []
        for j, y in pairs:
            take = [j] + [k for k in deps[j] if keep[k] and can(k, y)]
            keep[take] = False
            tail += [enc.agent_gene(y)] + [int(genes[k]) for k in take]
        given.append(np.concatenate([news[j] for j, _ in pairs]))
        return np.concatenate([genes[keep], tail]).astype(np.int32)

    crit = set(critical)
    for j in main:
        c = int(seg[j])
        if c not in crit:
            continue
        for k in main:
            y = int(seg[k])
            if y != c and can(j, y) and can(k, c):
                rows.append(moved([(j, y), (k, c)]))
                donors.append((c, y))
        for k in main:
            if k <= j or int(seg[k]) != c:
                continue
            for y1 in range(enc.n_agents):
                for y2 in range(enc.n_agents):
                    if y1 != y2 and c not in (y1, y2) and can(j, y1) and can(k, y2):
                        rows.append(moved([(j, y1), (k, y2)]))
                        donors.append((c, -1))
    if not rows:
        return (np.zeros((0, L + 4), dtype=np.int32), np.zeros((0, 2), dtype=np.int32),
                np.zeros((0, F), dtype=bool))
    return _stack(rows), np.asarray(donors, dtype=np.int32), _fact_mask(given, F)


def _stack(rows: list[np.ndarray]) -> np.ndarray:
    """Rows (1-D or 2-D) of different widths, 0-padded to the widest, as one int32 matrix."""
    rows = [np.atleast_2d(r) for r in rows]
    w = max(r.shape[1] for r in rows)
    return np.ascontiguousarray(np.concatenate([np.pad(r, ((0, 0), (0, w - r.shape[1])))
                                                for r in rows]), dtype=np.int32)


def _repair_setup(model: FitnessModel, pop: np.ndarray, room: int):
    """The achiever tables, and ``pop`` with ``room`` inactive genes more."""
    ach = achievers.achievers_of(model)
    return ach, np.ascontiguousarray(np.pad(pop, ((0, 0), (0, room))), dtype=np.int32)


def _chunks(model: FitnessModel, n: int) -> list[slice]:
    """Row blocks of at most :data:`CHUNK_CELLS` cells of state each."""
    step = max(1, CHUNK_CELLS // max(1, model.compiled.num_facts))
    return [slice(lo, min(n, lo + step)) for lo in range(0, max(n, 1), step)] if n > step \
        else [slice(0, n)]


def _ranked(model: FitnessModel, pop: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(feasible, cost) of every row, evaluated block by block (:func:`_chunks`);
    of each block's fitness only those two are kept (not its two states)."""
    parts = [(f.feasible, f.cost)
             for f in (evaluate(model, pop[c]) for c in _chunks(model, len(pop)))]
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def _settle(model: FitnessModel, pop: np.ndarray, donor: np.ndarray, given: np.ndarray,
            budget: Repair, rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """:func:`_settle_rows` block by block (:func:`_chunks`)."""
    parts, evals = [], 0
    for c in _chunks(model, len(pop)):
        rows, n = _settle_rows(model, pop[c], donor[c], given[c], budget, rng)
        parts.append(rows)
        evals += n
    return (parts[0], evals) if len(parts) == 1 else (_stack(parts), evals)


def _settle_rows(model: FitnessModel, pop: np.ndarray, donor: np.ndarray, given: np.ndarray,
                 budget: Repair, rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """Repair :func:`transferred` and :func:`paired` rows: a donor's step
    that fails for want of a fact in ``given`` (bool[M, F]: what only the
    moved tasks made) is dropped (it needed the task given away: cascade);
    any other failure, such as the moved task waiting for its new agent to
    get there, and any missing goal atom get an achiever inserted
    (load-balanced, see :func:`planner.ga.search.mutation.mut_insert_achiever`),
    ``budget.rounds`` times.  ``donor`` is int32[M] (one donor a row) or
    int32[M, k] (several, -1 padded).  (A trade's agents are donors and
    receivers at once: cascading on the agent alone dropped the task each
    received.)"""
    donor = np.asarray(donor, dtype=np.int32)
    donor = donor[:, None] if donor.ndim == 1 else donor
    ach, pop = _repair_setup(model, pop, budget.room)
    evals = 0
    for _ in range(budget.rounds):
        f = evaluate(model, pop)
        evals += len(pop)
        if bool(f.feasible.all()):
            break
        dropped = mutation.mut_drop_failing(pop, rng=rng, enc=model.encoding, rate=1.0,
                                            fail=f.fail)
        grown = mutation.mut_insert_achiever(pop, rng=rng, enc=model.encoding, rate=1.0,
                                             found=achievers.Findings.of(f), achievers=ach,
                                             compiled=model.compiled, explore=0.0,
                                             balance=1.0)
        fact = np.maximum(f.fail[:, 2], 0)
        cascade = ((f.fail[:, 0] >= 0) & (f.fail[:, 1] == kernel.F_MISSING)
                   & given[np.arange(len(pop)), fact] & (f.fail[:, 3:4] == donor).any(axis=1))
        pop = np.where(f.feasible[:, None], pop, np.where(cascade[:, None], dropped, grown))
        pop = np.ascontiguousarray(pop, dtype=np.int32)
    return pop, evals


def _repair(model: FitnessModel, pop: np.ndarray, budget: Repair,
            rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """:func:`_repair_rows` block by block (:func:`_chunks`)."""
    parts, evals = [], 0
    for c in _chunks(model, len(pop)):
        rows, n = _repair_rows(model, pop[c], budget, rng)
        parts.append(rows)
        evals += n
    return (parts[0], evals) if len(parts) == 1 else (_stack(parts), evals)


def _repair_rows(model: FitnessModel, pop: np.ndarray, budget: Repair,
                 rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """``budget.rounds`` of achiever insertion (the informed growth of
    :mod:`planner.ga.search.mutation`, no exploration) on every row."""
    ach, pop = _repair_setup(model, pop, budget.room)
    evals = 0
    for _ in range(budget.rounds):
        f = evaluate(model, pop)
        evals += len(pop)
        pop = mutation.mut_insert_achiever(pop, rng=rng, enc=model.encoding, rate=1.0,
                                           found=achievers.Findings.of(f), achievers=ach,
                                           compiled=model.compiled, explore=0.0,
                                           balance=model.config.balance_rate)
    return np.ascontiguousarray(pop, dtype=np.int32), evals


def _donors(donor: np.ndarray) -> np.ndarray:
    """int32[M, 2], -1 padded."""
    d = np.asarray(donor, dtype=np.int32)
    d = d[:, None] if d.ndim == 1 else d
    return np.pad(d, ((0, 0), (0, 2 - d.shape[1])), constant_values=-1)


def block(model: FitnessModel, genes: np.ndarray, rng: np.random.Generator) -> Candidates:
    """Hand a block of up to 4 consecutive tasks to another agent
    (:func:`reassigned`), repaired by achiever insertion."""
    rows = reassigned(model, genes, rng=rng)
    if not len(rows):
        return Candidates(rows)
    rows, n = _repair(model, rows, BLOCK_REPAIR, rng)
    return Candidates(rows, evals=n)


def transfer(model: FitnessModel, genes: np.ndarray, rng: np.random.Generator) -> Candidates:
    """Give one main task, with the steps that use what it made, to another
    agent (:func:`transferred`), settled (:func:`_settle`): the move that
    re-balances a plan in which one agent tours every site while others
    idle."""
    rows, donor, given = transferred(model, genes)
    if not len(rows):
        return Candidates(rows, donors=_donors(donor))
    rows, n = _settle(model, rows, donor, given, SETTLE, rng)
    return Candidates(rows, donors=_donors(donor), evals=n)


def pair(model: FitnessModel, genes: np.ndarray, rng: np.random.Generator) -> Candidates:
    """Move two main tasks at once, off a critical agent (:func:`paired`),
    settled."""
    rows, donor, given = paired(model, genes, critical_agents(model, genes))
    if not len(rows):
        return Candidates(rows, donors=donor)
    rows, n = _settle(model, rows, donor, given, SETTLE, rng)
    return Candidates(rows, donors=donor, evals=n)

