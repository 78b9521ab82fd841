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
- :func:`mut_drop_failing` makes the first failing task gene inactive;
- :func:`mut_repeat` repeats a step (or a short cycle of steps) k times
  where a numeric condition is short by about k of them (through
  :func:`mut_insert_achiever`, which reads the same findings).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np

from planner.ga.config import Informed
from planner.ga.encoding import Encoding
from planner.ga.heuristics import numeric
from planner.ga.heuristics.construct import Constructor
from planner.ga.search.init import random_genes
from planner.ga.sim import kernel, warmup
from planner.ga.sim.compiled import actions_by_item
from planner.ga.sim.compiled22 import derived_sources, timed_adds
from planner.ga.sim.fitness import initial_durations
from planner.ga.sim.rules import F_NUMERIC, _lin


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
    new_agent = enc.agent_gene(rng.integers(0, enc.n_agents, size=len(rows)))
    new_task = enc.task_gene(rng.integers(0, max(enc.n_tasks, 1), size=len(rows)))
    out[rows, col] = np.where(enc.is_agent_gene(old), new_agent, new_task)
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


def mut_insert_achiever(g: np.ndarray, *, rng: np.random.Generator, enc: Encoding,
                        rate: float, found: Findings, achievers: Achievers,
                        compiled=None, explore: float = 0.2,
                        balance: float = 0.0, repeat: float | None = None) -> np.ndarray:
    """Informed growth, for each chosen row of ``g``.

    ``found`` holds the fitness's findings for the rows of ``g``
    (:class:`Findings`); ``compiled`` the
    task's arrays (to prefer achievers whose start facts hold where they are
    inserted).  If a step fails on a fact, a random achiever of that fact
    (preferably one the step's agent can do and that applies there, then
    the one of lowest relaxed level, see :func:`relaxed_levels`; with
    probability ``explore`` any achiever; else
    another agent's, wrapped in agent genes so the failing agent's plan
    resumes after it) is inserted before it, or just after it when the
    fact is one of the step's at-end conditions only (an end fault) and
    the achiever makes it at its start (the snap walk's provider window
    then holds the end inside the achiever); a step failing a numeric
    condition (fuel, capacity) is moved to a random earlier place in its
    agent's plan; one failing otherwise (unbound, orphan) is made inactive.
    If no step fails, an achiever of a random unsatisfied goal atom is appended to its agent's plan; with
    probability ``balance`` (and several agents) that achiever is the one
    its agent would finish first (fewest start facts out of one step's
    reach, then the least plan duration so far + getting there + its own
    duration: :func:`planner.ga.sim.repair._pick_balanced`), else the one of
    lowest relaxed level with ties at random.  Balancing is what a makespan
    objective needs: random ties let one agent collect every main task.
    Inactive genes are consumed, so the length is kept; a row with too few
    is left unchanged.  (Compiled: :func:`planner.ga.sim.kernel.insert_achievers`.)
    Where the task has numeric conditions, with probability ``repeat``
    (None: :data:`REPEAT_RATE`, ``GAConfig.repeat_rate``'s default) a chosen
    row whose step fails a numeric condition, or whose numeric goal is
    unmet, is instead varied by :func:`repeat_genes`, as many repetitions
    as its inactive genes hold.
    """
    out = np.array(g, copy=True)
    rows = _chosen(len(out), rate, rng)
    if len(rows) == 0:
        return out
    u = rng.random((len(rows), 5))
    ach = achievers
    fail, final_facts = found.fail, found.final_facts
    ff = final_facts if found.fail_facts is None else found.fail_facts
    if compiled is None:
        A = len(enc.action_task)
        cpos = cneg = adds = dels = np.full((A, 1, 1), -1, dtype=np.int32)
    else:
        cpos, cneg = compiled.cond_pos, compiled.cond_neg
        adds, dels = compiled.add, compiled.delete
    warmup.join()   # a child compiling insert_achievers: wait for it, not compile it too
    pop = np.ascontiguousarray(out[rows], dtype=np.int32)
    grown = pop.copy()
    chosen = kernel.Findings(np.ascontiguousarray(fail[rows]),     # the kernel's bundle
                             np.ascontiguousarray(final_facts[rows]),
                             np.ascontiguousarray(ff[rows]))
    tables = kernel.RepairTables(ach.add_ptr, ach.add_idx, ach.del_ptr, ach.del_idx, ach.level,
                                 ach.duration, ach.goal_pos.astype(np.int32),
                                 ach.goal_neg.astype(np.int32), cpos, cneg, adds, dels)
    binding = kernel.Binding(enc.action_agent, enc.action_task, enc.bind, enc.n_agents)
    kernel.insert_achievers(pop, grown, chosen, u, tables, binding, explore, balance,
                            kernel.scratch(pop.shape[1], enc.n_agents))
    out[rows] = grown
    repeat = REPEAT_RATE if repeat is None else repeat
    if repeat > 0 and compiled is not None and _numeric(compiled) and \
            numeric.movable(compiled, ach.memo.setdefault("movable", {}), ("task",)):
        # drawn only for a task whose numeric conditions steps can close:
        # the others' seeded runs stay as they were
        again = rows[rng.random(len(rows)) < repeat]
        if len(again):
            out = _repeat_rows(out, g, again, found, rng=rng, enc=enc, achievers=ach,
                               compiled=compiled, keep_width=True)
    return out


# ------------------------------------------------------------- repetition

#: the default chance that :func:`mut_insert_achiever` repeats steps on a
#: row short of a numeric condition (``GAConfig.repeat_rate``'s)
REPEAT_RATE = Informed.repeat_rate
#: the most repetitions one application inserts (a gap of thousands is
#: closed over several generations, not by one row thousands of genes long)
MAX_REPEAT = 64
#: the longest cycle of steps repeated as one (load, drive, unload, drive back)
MAX_CYCLE = 4


def _numeric(compiled) -> bool:
    """Whether the task has numeric effects and numeric conditions (goal or
    start) that steps could be short of."""
    return bool(np.asarray(compiled.neff_n).any()
                and (int(compiled.goal_nn[0]) > 0 or np.asarray(compiled.ncond_n)[:, 0].any()))


def _simulation(achievers: Achievers, compiled, enc: Encoding):
    """The constructor's step simulation and numeric estimates of the task
    (:class:`planner.ga.heuristics.construct.Constructor`), built once."""
    con = achievers.memo.get("constructor")
    if con is None or con.enc is not enc or con.c is not compiled:
        con = Constructor(compiled, enc, achievers.goal_pos)
        achievers.memo["constructor"] = con
    return con


def _replay(con, enc: Encoding, row: np.ndarray, stop: int):
    """The steps of ``row`` before gene ``stop`` that apply, in gene order
    (start to end, as the constructor simulates a step): a list of (gene
    position, action, agent, facts before, values before), and the facts
    and values after them."""
    state, values = con.init.copy(), con.init_values.copy()
    n_agents, cur = enc.n_agents, -1
    steps = []
    for j in range(min(stop, len(row))):
        gene = int(row[j])
        if gene == 0:
            continue
        if gene <= n_agents:
            cur = gene - 1
            continue
        if cur < 0:
            continue
        a = int(enc.bind[gene - n_agents - 1, cur])
        if a >= 0 and con.applicable(a, state, values):
            steps.append((j, a, cur, state.copy(), values.copy()))
            con.apply(a, state, values)
    return steps, state, values


def _short(con, enc: Encoding, row: np.ndarray, fail: np.ndarray, rng: np.random.Generator,
           memo: dict):
    """Where ``row`` is short of a numeric condition: (gene position to
    insert at, condition, replayed steps before it, facts, values there),
    or None.  The first failing step's false numeric start condition when
    it fails on one (kind ``F_NUMERIC``), else, when every step applies, a
    random unmet numeric goal condition at the end."""
    c = con.c
    pos, kind, agent = int(fail[0]), int(fail[1]), int(fail[3])
    if pos >= 0:
        if kind != F_NUMERIC or agent < 0 or int(row[pos]) <= enc.n_agents:
            return None
        a = int(enc.bind[int(row[pos]) - enc.n_agents - 1, agent])
        if a < 0 or not numeric.movable(con.c, memo, ("a", a)):
            return None
        steps, state, values = _replay(con, enc, row, pos)
        vs = values.copy()
        con._set_duration(a, vs)
        conds = [numeric.condition(c, (a, 0, k)) for k in range(int(c.ncond_n[a, 0]))]
        conds = [x for x in conds if not (x[0] >= len(values) - 1).any()
                 and not numeric.holds(x, vs)]
        if not conds:
            return None
        return pos, conds[0], steps, state, values
    if not numeric.movable(con.c, memo, ("g",)):
        return None
    steps, state, values = _replay(con, enc, row, len(row))
    conds = [numeric.condition(c, ("g", k)) for k in range(int(c.goal_nn[0]))]
    unmet = [x for x in conds if not numeric.holds(x, values)]
    if not unmet:
        return None
    last = int(np.nonzero(row)[0].max(initial=-1)) + 1
    return last, unmet[int(rng.integers(len(unmet)))], steps, state, values


def _cycle(steps: list, i: int, after: np.ndarray) -> int:
    """How many of the replayed steps up to ``steps[i]`` form the shortest
    cycle ending there: the facts before the first equal ``after``, the
    facts after ``steps[i]`` (load, drive, unload, drive back); 1 when none
    of up to :data:`MAX_CYCLE` steps does."""
    for w in range(1, min(MAX_CYCLE, i + 1) + 1):
        if np.array_equal(steps[i - w + 1][3], after):
            return w
    return 1


def _genes_of(enc: Encoding, acts: list[tuple[int, int]], k: int, context: int) -> list[int]:
    """The genes of ``k`` copies of the (action, agent) sequence ``acts``,
    inserted where agent ``context`` is current: an agent gene where the
    agent changes, and ``context`` again after them."""
    genes: list[int] = []
    cur = context
    for _ in range(k):
        for a, ag in acts:
            if ag >= 0 and ag != cur:
                genes.append(ag + 1)
                cur = ag
            genes.append(enc.n_agents + 1 + int(enc.action_task[a]))
    if context >= 0 and cur != context:
        genes.append(context + 1)
    return genes


def _fit(enc: Encoding, acts: list[tuple[int, int]], k: int, context: int,
         room: int | None) -> list[int] | None:
    """:func:`_genes_of` with as many of the ``k`` copies as ``room`` genes
    hold (None: not one)."""
    while k >= 1:
        genes = _genes_of(enc, acts, k, context)
        if room is None or len(genes) <= room:
            return genes
        k = min(k - 1, k * room // max(len(genes), 1))
    return None


def _context(enc: Encoding, row: np.ndarray, at: int) -> int:
    """The agent current just before gene ``at`` of ``row`` (-1: none)."""
    return int(enc.segments(row[:at])[-1]) if at > 0 else -1


def repeat_genes(con, enc: Encoding, row: np.ndarray, fail: np.ndarray, *,
                 rng: np.random.Generator, memo: dict | None = None,
                 room: int | None = None) -> np.ndarray | None:
    """Row ``row`` (its fitness's first failure ``fail``, int32[4]) with a
    numeric condition it is short of closed by repetition, or None when it
    is short of none (or nothing moves it).

    The condition (:func:`_short`) is short by a gap ``g``.  The last step
    before it that moves it the right way, by ``d`` there, is repeated
    ``ceil(g / d)`` times (at most :data:`MAX_REPEAT`) just after itself,
    with the steps before it that form a cycle with it (:func:`_cycle`);
    when no step before it moves it, the mover of least numeric estimate
    (:func:`planner.ga.heuristics.numeric.rank_movers`) is inserted as many
    times at the place (the search then reaches its conditions).  ``con``:
    the task's :class:`~planner.ga.heuristics.construct.Constructor`;
    ``memo``: what it learns of the task (kept by the caller across calls);
    ``room``: the most genes it may add (fewer repetitions then; None if
    it cannot add one)."""
    short = _short(con, enc, row, fail, rng, {} if memo is None else memo)
    if short is None:
        return None
    at, cond, steps, state, values = short
    idx, coef, const, op = cond
    m = idx >= 0
    v = float(_lin(idx, coef, const, values))
    g = numeric.gap(v, op)
    want = numeric.direction(v, op)
    for i in range(len(steps) - 1, -1, -1):
        j, b, ag, _facts, vals = steps[i]
        d = want * con.change(b, idx[m], coef[m], vals)
        if d > 0:
            k = min(numeric.repetitions(g, d), MAX_REPEAT)
            after = steps[i + 1][3] if i + 1 < len(steps) else state
            w = _cycle(steps, i, after)
            acts = [(s[1], s[2]) for s in steps[i - w + 1:i + 1]]
            genes = _fit(enc, acts, k, ag, room)
            if genes is None:
                return None
            return np.concatenate([row[:j + 1], np.asarray(genes, dtype=row.dtype), row[j + 1:]])
    h, _ = con.h_add(state)
    ranked = numeric.rank_movers(con, state, values, h, cond)
    if not ranked:
        return None
    _, b, k = ranked[0]
    context = _context(enc, row, at)
    ag = int(enc.action_agent[b])
    if ag < 0:
        ag = context if context >= 0 else 0
    genes = _fit(enc, [(b, ag)], min(k, MAX_REPEAT), context, room)
    if genes is None:
        return None
    return np.concatenate([row[:at], np.asarray(genes, dtype=row.dtype), row[at:]])


def _repeat_rows(out: np.ndarray, g: np.ndarray, rows: np.ndarray, found: Findings, *,
                 rng: np.random.Generator, enc: Encoding, achievers: Achievers,
                 compiled, keep_width: bool) -> np.ndarray:
    """``out`` with each of ``rows`` replaced by :func:`repeat_genes` of
    the original row ``g[r]`` where that finds a shortfall: within the
    row's inactive genes when ``keep_width``, else widened with inactive
    genes to the longest."""
    con = _simulation(achievers, compiled, enc)
    new = {}
    for r in rows.tolist():
        x = repeat_genes(con, enc, np.asarray(g[r]), found.fail[r], rng=rng,
                         memo=achievers.memo.setdefault("movable", {}),
                         room=int((g[r] == 0).sum()) if keep_width else None)
        if x is not None:
            new[r] = x[x != 0]
    if not new:
        return out
    width = max(out.shape[1], max(len(x) for x in new.values()))
    out = np.pad(out, ((0, 0), (0, width - out.shape[1])))
    for r, x in new.items():
        out[r] = 0
        out[r, :len(x)] = x
    return out


def mut_repeat(g: np.ndarray, *, rng: np.random.Generator, enc: Encoding, rate: float,
               found: Findings, achievers: Achievers, compiled) -> np.ndarray:
    """Repetition, for each chosen row of ``g`` (whose fitness's findings are
    ``found``): where it is short of a numeric condition by about k steps,
    a step (or a short cycle of steps) that moves it is repeated k times
    (:func:`repeat_genes`); other rows are returned unchanged.  The result
    may be wider (inactive genes appended)."""
    out = np.array(g, copy=True)
    rows = _chosen(len(out), rate, rng)
    if len(rows) == 0 or not _numeric(compiled):
        return out
    return _repeat_rows(out, g, rows, found, rng=rng, enc=enc, achievers=achievers,
                        compiled=compiled, keep_width=False)


def warm_insert_achiever(pop: np.ndarray, *, enc: Encoding, achievers: Achievers,
                         compiled) -> np.ndarray:
    """:func:`mut_insert_achiever` on ``pop`` (int32[1, L]) with no failure
    found, as the search calls it: what :mod:`planner.ga.sim.warmup`'s child
    calls to compile ``kernel.insert_achievers`` with the search's types."""
    found = Findings(np.full((len(pop), 4), -1, dtype=np.int32),
                     np.zeros((len(pop), compiled.num_facts), dtype=np.bool_))
    return mut_insert_achiever(pop, rng=np.random.default_rng(0), enc=enc, rate=1.0,
                               found=found, achievers=achievers, compiled=compiled)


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

