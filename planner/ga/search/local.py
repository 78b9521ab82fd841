"""Local search on one chromosome: the polishing step of the genetic planner.

The GA finds a feasible plan early and then improves it slowly: a plan that
makes a detour (``goto a b``, ``goto b c`` where ``goto a c`` would do) or
carries a step that does nothing for the goal costs makespan, but no single
random mutation removes it without breaking the plan.  :func:`polish` is a
best-improvement hill climb over small, plan-preserving edits (the *climb
moves*), evaluated all at once with the fitness kernel (one population of
neighbours per round, each walked from the chromosome's recorded state
before its first edited gene: :func:`planner.ga.fitness.evaluate_near`)::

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
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Callable
from weakref import WeakKeyDictionary

import numpy as np

from planner.ga.search import mutation
from planner.ga.sim import kernel
from planner.ga.sim.fitness import Fitness, FitnessModel, evaluate, evaluate_near


# ----------------------------------------------------------------- budgets

@dataclass(frozen=True)
class Budget:
    """How much work one :func:`polish` may do."""

    rounds: int = 100     # rounds of one hill climb at most
    batch: int = 4096     # neighbours evaluated in one kernel call
    kicks: int = 3        # kick rounds at most
    width: int = 3        # climbs from each kick group's cheapest starts
    cleaned: int = 6      # starts cleaned up to rank them (Moves.cleanup), per group


@dataclass(frozen=True)
class Repair:
    """The repair of kicked chromosomes: ``rounds`` of re-evaluation and
    achiever insertion, ``room`` inactive genes added for the insertions."""

    rounds: int
    room: int


# Kick rows, or neighbours, evaluated at once at most, in rows x facts: a fitness holds two
# bool[M, F] states, and at 40 AUVs x 120 tasks (F about 6,000, tens of
# thousands of block rows) one call's states were 800 MB.  Below it (the
# case study, IPC instances) everything is one call, as before
# (neighbours: budget.batch).
CHUNK_CELLS = 1 << 23


SHORT = Budget(kicks=3, width=3)      # the memetic polish and the extra final starts
LONG = Budget(kicks=6, width=2, cleaned=4)    # the final polish of the best individual
BLOCK_REPAIR = Repair(rounds=4, room=8)   # a block of tasks given to another agent
SETTLE = Repair(rounds=10, room=10)       # one or two main tasks moved


# --------------------------------------------------------------- candidates

@dataclass(frozen=True, eq=False)
class Candidates:
    """The chromosomes a move proposes.

    rows: int32[M, W], active genes first, 0-padded (a climb move's: an
        :class:`_Edited` or :class:`_Joined`, its rows made by index, ``rows[i]``).
    order: int64[M] (climb moves): the neighbourhood is tried in this order,
        ties in cost going to the first: the position of the gene the edit
        starts from, then the kind of edit (:data:`KINDS`).
    donors: int32[M, 2] (transfers, pairs): the agents work was taken
        from, -1 padded.
    evals: individuals simulated to make them (kicks repair their rows).
    """

    rows: np.ndarray
    order: np.ndarray | None = None
    donors: np.ndarray | None = None
    evals: int = 0


# The kinds of climb edit, in the order the neighbours of one gene are tried.
KINDS = ("drop", "retarget", "there and back", "reorder", "cut", "far there and back",
         "far cut")
_DROP, _RETARGET, _BACK, _REORDER, _CUT, _FAR_BACK, _FAR_CUT = range(len(KINDS))


class _Tables:
    """What the climb moves look up per action or task of one model: the
    facts an action makes and needs (:meth:`Steps.feeds`) and a task's
    alternatives for an agent (:meth:`Steps.alternatives`).  Kept per model
    (:func:`_tables`), not per neighbourhood: a polish builds hundreds of
    neighbourhoods of nearly the same chromosome, and deriving these again
    for each was a quarter of its Python time."""

    def __init__(self) -> None:
        self.alts: dict[tuple[int, int], np.ndarray] = {}
        self.made: dict[int, set[int]] = {}
        self.needs: dict[int, set[int]] = {}
        self.feeds: dict[tuple[int, int], bool] = {}
        self.kinds: list | None = None


_TABLES: "WeakKeyDictionary[FitnessModel, _Tables]" = WeakKeyDictionary()


def _tables(model: FitnessModel) -> _Tables:
    t = _TABLES.get(model)
    if t is None:
        t = _TABLES[model] = _Tables()
    return t


class Steps:
    """A chromosome as the climb moves read it, derived once per
    neighbourhood and shared by its moves (each move deriving it again
    tripled the neighbourhood's build time)."""

    def __init__(self, model: FitnessModel, genes: np.ndarray) -> None:
        enc = model.encoding
        self.model, self.genes = model, genes
        self.seg = enc.segments(genes)
        self.action = enc.actions(genes, self.seg)
        self.task = enc.is_task_gene(genes) & (self.seg >= 0)   # a task gene with an agent
        self.next = self._next_by(self.seg.tolist())             # that agent's next task gene
        self._t = _tables(model)

    def _next_by(self, key: list) -> np.ndarray:
        """The next task gene with the same ``key`` after each task gene."""
        out = np.full(len(self.genes), -1, dtype=np.int64)
        last: dict = {}
        for j in range(len(self.genes) - 1, -1, -1):
            if self.task[j]:
                out[j] = last.get(key[j], -1)
                last[key[j]] = j
        return out

    @cached_property
    def next_kind(self) -> np.ndarray:
        """The agent's next task gene of the same *kind* (a schema's
        parameter types, so that goto-below-surface and goto-above-surface
        count as one): the next move of a mover, however many other tasks
        lie between."""
        enc, m = self.model.encoding, self.model
        if self._t.kinds is None:
            self._t.kinds = [tuple(tuple(t) for _, t in p) for p in m.task.schema_parameters]
        kinds = self._t.kinds
        schema = enc.task_schema[np.maximum(enc.task_of(self.genes), 0)].tolist()
        return self._next_by([(a, kinds[s]) for a, s in zip(self.seg.tolist(), schema)])

    def later_kind(self, j: int) -> list[int]:
        """Every later task gene of ``j``'s agent and kind."""
        out, k = [], int(self.next_kind[j])
        while k >= 0:
            out.append(k)
            k = int(self.next_kind[k])
        return out

    def feeds(self, j: int, k: int) -> bool:
        """Does step j establish a fact step k starts from (so that with j
        gone, k must start elsewhere: a detour cut)?"""
        a, b = int(self.action[j]), int(self.action[k])
        if a < 0 or b < 0:
            return True
        t = self._t
        hit = t.feeds.get((a, b))
        if hit is None:
            comp = self.model.compiled
            if a not in t.made:
                adds, dels = comp.add[a].ravel(), comp.delete[a].ravel()
                t.made[a] = set(adds[adds >= 0].tolist()) - set(dels[dels >= 0].tolist())
            if b not in t.needs:
                pre = comp.cond_pos[b, 0]
                t.needs[b] = set(pre[pre >= 0].tolist())
            hit = t.feeds[(a, b)] = not t.made[a].isdisjoint(t.needs[b])
        return hit

    def alternatives(self, j: int) -> np.ndarray:
        """The genes of the tasks similar to gene j's (Encoding.retargets)
        that its agent can do."""
        enc = self.model.encoding
        key = (int(enc.task_of(self.genes[j])), int(self.seg[j]))
        alts = self._t.alts
        if key not in alts:
            near = enc.retargets[key[0]]
            alts[key] = enc.task_gene(near[enc.bind[near, key[1]] >= 0])
        return alts[key]


def _edits(s: Steps, kind: int, at, drop=(), put=()) -> Candidates:
    """Candidates of one kind: row i is ``s.genes`` with the genes at
    ``drop[0][i]`` (and ``drop[1][i]``) dropped and gene ``put[n][1][i]``
    set at ``put[n][0][i]``; ``at[i]``: the position the edit starts from.
    Dropped genes are closed up, inactive genes pad the end.  The rows are
    made when asked for (:class:`_Edited`)."""
    at = np.asarray(at, dtype=np.int64)
    return Candidates(_Edited(s.genes, len(at), drop, put), at * len(KINDS) + kind)


class _Edited:
    """The rows of one kind of climb edit, made only for the indices asked
    (``rows[i]``, ``i`` an index array), so that a neighbourhood holds its
    edits, not its rows: the climb evaluates them a block at a time, and at
    40 x 120 the neighbourhoods' rows were the search's memory peak."""

    def __init__(self, genes: np.ndarray, n: int, drop, put) -> None:
        self.genes, self.n = np.asarray(genes, dtype=np.int32), n
        self.drop = [np.broadcast_to(np.asarray(pos, dtype=np.int64), (n,)) for pos in drop]
        self.put = [(np.broadcast_to(np.asarray(pos, dtype=np.int64), (n,)),
                     np.broadcast_to(np.asarray(gene), (n,))) for pos, gene in put]

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i: np.ndarray) -> np.ndarray:
        i = np.asarray(i, dtype=np.int64)
        L = len(self.genes)
        out = np.tile(self.genes, (len(i), 1))
        rows = np.arange(len(i))
        for pos, gene in self.put:
            out[rows, pos[i]] = gene[i]
        if self.drop:
            # every row drops the same number of genes: keep the others in order,
            # pad at the end (a bool mask, where a sort of the rows took 3 x the
            # rows' memory)
            keep = np.ones(out.shape, dtype=bool)
            for pos in self.drop:
                keep[rows, pos[i]] = False
            closed = out[keep].reshape(len(i), L - len(self.drop))
            out[:, :L - len(self.drop)] = closed
            out[:, L - len(self.drop):] = 0
        return out


class _Joined:
    """Row sources (matrices, :class:`_Edited`) one after the other, rows
    taken by index (``rows[i]``) from the source each index falls in."""

    def __init__(self, parts: list, width: int) -> None:
        self.parts, self.width = parts, width
        sizes = np.array([len(p) for p in parts], dtype=np.int64)
        self.starts = np.cumsum(sizes) - sizes
        self.n = int(sizes.sum())

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i: np.ndarray) -> np.ndarray:
        i = np.asarray(i, dtype=np.int64)
        part = np.searchsorted(self.starts, i, side="right") - 1   # (empty parts: skipped)
        out = np.empty((len(i), self.width), dtype=np.int32)
        for p in np.unique(part).tolist():
            m = part == p
            out[m] = self.parts[p][i[m] - self.starts[p]]
        return out


def _join(width: int, *parts: Candidates) -> Candidates:
    return Candidates(_Joined([p.rows for p in parts], width),
                      np.concatenate([p.order for p in parts]))


def _each(js: list[int], alts) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``js`` repeated once per gene of ``alts(j)``, and those genes."""
    genes = [alts(j) for j in js]
    n = [len(g) for g in genes]
    return (np.repeat(np.asarray(js, dtype=np.int64), n),
            np.concatenate(genes).astype(np.int64) if genes else np.zeros(0, dtype=np.int64))


# -------------------------------------------------------------- climb moves

ClimbMove = Callable[[Steps], Candidates]


def drop(s: Steps) -> Candidates:
    """Drop one gene (a redundant step), or a task gene and its agent's
    next one (there and back)."""
    j = np.arange(len(s.genes))
    k = np.nonzero(s.next >= 0)[0]
    return _join(len(s.genes), _edits(s, _DROP, j, drop=(j,)),
                 _edits(s, _BACK, k, drop=(k, s.next[k])))


def retarget(s: Steps) -> Candidates:
    """Replace a task gene by a similar task of its agent (another target)."""
    j, g = _each(np.nonzero(s.task)[0].tolist(), s.alternatives)
    return _edits(s, _RETARGET, j, put=((j, g),))


def reorder(s: Steps) -> Candidates:
    """Swap a task gene with its agent's next one (another order, other
    overlaps)."""
    j = np.nonzero(s.next >= 0)[0]
    k = s.next[j]
    return _edits(s, _REORDER, j, put=((j, s.genes[k]), (k, s.genes[j])))


def _cut(s: Steps, kind: int, target: np.ndarray) -> Candidates:
    """Drop task gene j and re-aim gene ``target[j]`` where j fed it."""
    js = [j for j in np.nonzero(target >= 0)[0].tolist() if s.feeds(j, int(target[j]))]
    j, g = _each(js, lambda j: s.alternatives(int(target[j])))
    return _edits(s, kind, j, drop=(j,), put=((target[j], g),))


def cut(s: Steps) -> Candidates:
    """Drop a task gene and re-aim its agent's next one where the dropped
    step fed it (a detour cut)."""
    return _cut(s, _CUT, s.next)


def far_drop(s: Steps) -> Candidates:
    """Drop a task gene and a later one of its agent and kind (there and
    back across other steps)."""
    pairs = [(j, k) for j in np.nonzero(s.task)[0].tolist() for k in s.later_kind(j)
             if k != s.next[j]]
    j, k = np.asarray(pairs, dtype=np.int64).reshape(-1, 2).T
    return _edits(s, _FAR_BACK, j, drop=(j, k))


def far_cut(s: Steps) -> Candidates:
    """Drop a task gene and re-aim its agent's next task gene of the same
    kind, where the dropped step fed it (e.g. the return move of a
    transferred task)."""
    return _cut(s, _FAR_CUT, np.where(s.next_kind != s.next, s.next_kind, -1))


def trade(s: Steps) -> Candidates:
    """Two agents, one of them with a plan, swap their whole plans (agent
    genes renamed): with heterogeneous agents the faster one should take
    the longer tour.  Tried after every edit."""
    enc, genes = s.model.encoding, s.genes
    used = {y for y in range(enc.n_agents) if (genes == enc.agent_gene(y)).any()}
    rows = []
    for x in range(enc.n_agents):
        for y in range(x + 1, enc.n_agents):
            if x in used or y in used:
                gx, gy = enc.agent_gene(x), enc.agent_gene(y)
                r = genes.copy()
                r[genes == gx], r[genes == gy] = gy, gx
                rows.append(r)
    out = np.asarray(rows, dtype=np.int32).reshape(-1, len(genes))
    return Candidates(out, np.full(len(out), len(genes) * len(KINDS), dtype=np.int64))


CLIMB: tuple[ClimbMove, ...] = (drop, retarget, reorder, cut, trade)
FAR: tuple[ClimbMove, ...] = CLIMB + (far_drop, far_cut)
CLEANUP: tuple[ClimbMove, ...] = (drop, cut, far_drop, far_cut)   # what a repaired start needs


def neighbours(model: FitnessModel, genes: np.ndarray,
               moves: tuple[ClimbMove, ...] = CLIMB) -> np.ndarray:
    """The candidates of ``moves`` for the active-genes-only chromosome
    ``genes`` (int32[L]) as one population int32[M, L], in their
    ``order``."""
    nb = _Neighbourhood(model, genes, moves)
    return nb.rows(0, len(nb))


class _Neighbourhood:
    """:func:`neighbours`, kept as the moves made it (their edits, not their
    rows: :class:`_Edited`) and handed out a block at a time in the
    neighbourhood's order: the climb evaluates it in blocks anyway, and the
    whole neighbourhood as one matrix (twice, once put in order) was the
    search's memory peak at 40 x 120 (+240 MB)."""

    def __init__(self, model: FitnessModel, genes: np.ndarray,
                 moves: tuple[ClimbMove, ...]) -> None:
        s = Steps(model, genes)
        parts = [move(s) for move in moves]
        self.joined = _Joined([p.rows for p in parts], len(genes))
        # row k of the neighbourhood is row source[k] of the parts, joined
        self.source = np.argsort(np.concatenate([p.order for p in parts]), kind="stable")

    def __len__(self) -> int:
        return len(self.source)

    def rows(self, lo: int, hi: int) -> np.ndarray:
        """Rows ``lo:hi`` of the neighbourhood, int32[hi - lo, L]."""
        return self.joined[self.source[lo:hi]]


def _climb(model: FitnessModel, x: np.ndarray, fx: Fitness, moves: tuple[ClimbMove, ...],
           budget: Budget, memo: dict, late: "_Latch"
           ) -> tuple[np.ndarray, Fitness, int]:
    """Best-improvement hill climb by :func:`neighbours` (feasible ones
    only), until no neighbour is cheaper, ``budget.rounds`` or ``late()``.

    ``memo`` (one per :func:`polish`) maps every chromosome a climb passed
    through to where that climb ended: the climb is deterministic, and
    climbs from different starts mostly run into the same few optima, so
    the rest of such a climb is known without evaluating it."""
    evals = 0
    path = []
    for _ in range(budget.rounds):
        key = (moves, budget.rounds, budget.batch, x.tobytes())
        if key in memo:
            x, fx = memo[key]
            break
        if late():
            return x, fx, evals     # cut short: not where this climb ends
        path.append(key)
        nb = _Neighbourhood(model, x, moves)
        best_cost, best_row, best_fit = float(fx.cost[0]), None, None
        batch = min(budget.batch, max(1, CHUNK_CELLS // max(1, model.compiled.num_facts)))
        for lo in range(0, len(nb), batch):
            part = nb.rows(lo, lo + batch)
            f = evaluate_near(model, x, part)
            evals += len(part)
            late.spend(len(part))
            cost = np.where(f.feasible, f.cost, np.inf)
            b = int(np.argmin(cost))
            if cost[b] < best_cost - 1e-9:
                best_cost, best_row, best_fit = float(cost[b]), part[b], f.take(np.array([b]))
        del nb                 # not alive while the next neighbourhood is built
        if best_row is None:
            break
        x, fx = _active(best_row), best_fit
    for key in path:
        memo[key] = (x, fx)
    return x, fx, evals


def _active(row: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(row[row > 0], dtype=np.int32)


# --------------------------------------------------------------- kick moves

KickMove = Callable[[FitnessModel, np.ndarray, np.random.Generator], Candidates]


MAX_BLOCKS = 4096   # block kicks made at most (then a random sample of them)


def reassigned(model: FitnessModel, genes: np.ndarray, max_block: int = 4,
               rng: np.random.Generator | None = None) -> np.ndarray:
    """Chromosomes in which a block of up to ``max_block`` consecutive task
    genes of one agent is handed to another agent (appended as that agent's
    last tasks), the rest unchanged; they usually need repair (the other
    agent must first get there).  Past :data:`MAX_BLOCKS` (tasks x block
    sizes x agents: 64,000 rows, 170 MB, at 40 AUVs x 120 tasks) a sample
    of that many, drawn with ``rng``."""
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
    ach = mutation.build_achievers(model.compiled, model.task.goal)
    return ach, np.ascontiguousarray(np.pad(pop, ((0, 0), (0, room))), dtype=np.int32)


def _chunks(model: FitnessModel, n: int) -> list[slice]:
    """Row blocks of at most :data:`CHUNK_CELLS` cells of state each."""
    step = max(1, CHUNK_CELLS // max(1, model.compiled.num_facts))
    return [slice(lo, min(n, lo + step)) for lo in range(0, max(n, 1), step)] if n > step \
        else [slice(0, n)]


def _ranked(model: FitnessModel, pop: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(feasible, cost) of every row, evaluated block by block (:func:`_chunks`);
    of each block's fitness only those two are kept (its two states are 16 MB
    at 40 x 120)."""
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
    (load-balanced, see :func:`planner.ga.mutation.mut_insert_achiever`),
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
                                             found=mutation.Findings.of(f), achievers=ach,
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
    :mod:`planner.ga.mutation`, no exploration) on every row."""
    ach, pop = _repair_setup(model, pop, budget.room)
    evals = 0
    for _ in range(budget.rounds):
        f = evaluate(model, pop)
        evals += len(pop)
        pop = mutation.mut_insert_achiever(pop, rng=rng, enc=model.encoding, rate=1.0,
                                           found=mutation.Findings.of(f), achievers=ach,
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


class _Latch:
    """When a polish stops: ``out_of_time`` polled until it first says True,
    or the individuals simulated (:meth:`spend`) reaching ``allowance``;
    True from then on without asking again.  ``on_spend`` is told the
    running count (a progress display)."""

    def __init__(self, poll: Callable[[], bool] | None = None, allowance: int | None = None,
                 on_spend: Callable[[int], None] | None = None) -> None:
        self.poll, self.allowance, self.on_spend = poll, allowance, on_spend
        self.spent, self.passed = 0, False

    def spend(self, n: int) -> None:
        self.spent += n
        if self.on_spend is not None:
            self.on_spend(self.spent)

    def __call__(self) -> bool:
        if not self.passed:
            self.passed = ((self.allowance is not None and self.spent >= self.allowance)
                           or (self.poll is not None and bool(self.poll())))
        return self.passed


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
    ``memo``: where climbs end (see :func:`_climb`), shared by the polishes
    of one run (a climb is a function of its start, its moves and the
    budget's rounds and batch); None: this polish's own.  ``seen`` is
    called with every feasible climb's end, kept or not: the Pareto search
    collects them, as a plan this weighting rejects may be a trade-off of
    the front.  ``allowance``: the individuals this polish may simulate
    (None: no bound but the budget's counts); it stops at the first poll
    past them (so it may go over by one neighbourhood or kick move), with
    the best so far.  ``on_spend`` is told the running count of individuals
    simulated (a progress display).
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    # every individual simulated is spent on the latch, which ends the polish
    # at the allowance (the climbs spend theirs as they go)
    late = _Latch(out_of_time, allowance, on_spend)
    x = _active(np.asarray(chromosome, dtype=np.int32))
    fx = evaluate(model, x[None, :])
    late.spend(1)
    if not bool(fx.feasible[0]) or len(x) == 0:
        return x, fx, late.spent
    memo = {} if memo is None else memo
    if len(memo) * max(len(x), 1) > _MEMO_GENES:
        memo.clear()
    x, fx, _ = _climb(model, x, fx, moves.climb, budget, memo, late)
    if seen is not None:
        seen(x)
    for _ in range(budget.kicks):
        groups, _ = _kick_groups(model, x, moves.kicks, rng, late)
        if not groups:
            break
        improved = False
        for cand, climb in groups:
            cand = np.ascontiguousarray(cand, dtype=np.int32)
            feasible, cost = _ranked(model, cand)
            late.spend(len(cand))
            ok = np.nonzero(feasible)[0]
            ok = ok[np.argsort(cost[ok], kind="stable")]
            if moves.cleanup is not None:
                ok, _ = _cleaned_starts(model, x, cand, ok, moves.cleanup, budget, memo, late)
            for i in ok[:budget.width].tolist():
                if late():
                    return x, fx, late.spent
                y = _active(cand[i])
                y, fy, _ = _climb(model, y, evaluate(model, y[None, :]), climb, budget, memo,
                                  late)
                late.spend(1)
                if seen is not None and bool(fy.feasible[0]):
                    seen(y)
                if float(fy.cost[0]) < float(fx.cost[0]) - 1e-9:
                    x, fx, improved = y, fy, True
        if not improved or late():
            break
    return x, fx, late.spent


def _kick_groups(model: FitnessModel, x: np.ndarray, kicks: tuple[Kick, ...],
                 rng: np.random.Generator, late: _Latch
                 ) -> tuple[list[tuple[np.ndarray, tuple[ClimbMove, ...]]], int]:
    """The non-empty groups of kick starts from ``x`` (all made from the
    same ``x``, before any is climbed) with their climb moves, and the
    individuals simulated making them (spent on ``late`` too); none once
    ``late()``."""
    groups, evals = [], 0
    for kick in kicks:
        made = []
        for move in kick.moves:
            if late():
                return [], evals
            c = move(model, x, rng)
            evals += c.evals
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
    return groups, evals


def _cleaned_starts(model: FitnessModel, x: np.ndarray, cand: np.ndarray, ok: np.ndarray,
                    cleanup: tuple[ClimbMove, ...], budget: Budget, memo: dict,
                    late: _Latch) -> tuple[np.ndarray, int]:
    """The rows ``ok`` of ``cand`` (feasible, cheapest first) reduced to one
    per assignment of the main tasks other than ``x``'s, the ``budget.cleaned``
    cheapest cleaned up in place (a climb by ``cleanup``) and ranked by
    their cleaned cost; and the individuals simulated (spent on ``late``)."""
    seen = set(assignments(model, x[None, :]))
    keys = assignments(model, cand)
    keep = []
    for i in ok.tolist():
        if keys[i] not in seen:
            seen.add(keys[i])
            keep.append(i)
    ok = np.asarray(keep, dtype=np.int64)[:budget.cleaned]
    clean, evals = [], 0
    for i in ok.tolist():
        if late():
            return ok[:len(clean)][np.argsort(clean, kind="stable")], evals
        y = _active(cand[i])
        y, fy, n = _climb(model, y, evaluate(model, y[None, :]), cleanup, budget, memo, late)
        evals += n + 1
        late.spend(1)
        clean.append(float(fy.cost[0]))
        cand[i] = 0
        cand[i, :len(y)] = y
    return ok[np.argsort(clean, kind="stable")], evals
