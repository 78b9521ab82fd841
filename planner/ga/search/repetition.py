"""Repetition: a step (or a short cycle of steps) repeated k times where a
numeric condition is short by about k of them (issue 24).

:func:`repeat_genes` finds, in the construction's simulation of a row,
the condition that fails or the numeric goal left short, the step (or the
cycle of up to :data:`MAX_CYCLE` steps) that moves it, and how many more
times it is needed; :func:`repeat_rows` applies it to chosen rows.  The
informed insertion (:func:`planner.ga.search.mutation.mut_insert_achiever`,
at ``GAConfig.repeat_rate``) and :func:`planner.ga.search.mutation.mut_repeat`
call it.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from planner.ga.config import Informed
from planner.ga.encoding import Encoding
from planner.ga.heuristics import numeric
from planner.ga.heuristics.construct import Constructor
from planner.ga.search.achievers import Achievers, Findings
from planner.ga.sim.rules import F_NUMERIC, _lin

#: the default chance that :func:`mut_insert_achiever` repeats steps on a
#: row short of a numeric condition (``GAConfig.repeat_rate``'s)
REPEAT_RATE = Informed.repeat_rate
#: the most repetitions one application inserts (a gap of thousands is
#: closed over several generations, not by one row thousands of genes long)
MAX_REPEAT = 64
#: the longest cycle of steps repeated as one (load, drive, unload, drive back)
MAX_CYCLE = 4
#: the most bytes of replayed states a run keeps (:class:`Replays`)
REPLAY_BYTES = 32 << 20


def numeric_task(compiled) -> bool:
    """Whether the task has numeric effects and numeric conditions (goal or
    start) that steps could be short of."""
    return bool(np.asarray(compiled.neff_n).any()
                and (int(compiled.goal_nn[0]) > 0 or np.asarray(compiled.ncond_n)[:, 0].any()))


class Replays:
    """The replays of the active genes seen (:func:`_replay`), newest kept
    within :data:`REPLAY_BYTES`.  The rows a generation varies are mostly an
    elite's or a parent's with one change, so most replays repeat one seen
    before (19 of 20 in a run on the tanks fixture); replaying each in
    Python was most of a numeric run's time."""

    def __init__(self, budget: int = REPLAY_BYTES):
        self.budget, self.size = budget, 0
        self.kept: OrderedDict[bytes, tuple] = OrderedDict()

    def get(self, key: bytes):
        hit = self.kept.get(key)
        if hit is not None:
            self.kept.move_to_end(key)
        return hit

    def put(self, key: bytes, replay: tuple) -> None:
        size = _bytes(key, replay)
        if size > self.budget:
            return
        self.kept[key] = replay
        self.size += size
        while self.size > self.budget:
            self.size -= _bytes(*self.kept.popitem(last=False))


def _bytes(key: bytes, replay: tuple) -> int:
    """What a kept replay holds: its key, and the facts and values before
    each step and after the last."""
    steps, state, values = replay
    return len(key) + (len(steps) + 1) * (state.nbytes + values.nbytes)


def _simulation(achievers: Achievers, compiled, enc: Encoding):
    """The constructor's step simulation and numeric estimates of the task
    (:class:`planner.ga.heuristics.construct.Constructor`), built once, and
    its :class:`Replays`."""
    con = achievers.memo.get("constructor")
    if con is None or con.enc is not enc or con.c is not compiled:
        con = Constructor(compiled, enc, achievers.goal_pos)
        achievers.memo["constructor"] = con
        achievers.memo["replays"] = Replays()
    return con, achievers.memo["replays"]


def _replay(con, enc: Encoding, row: np.ndarray, stop: int, replays: Replays | None = None):
    """The steps of ``row`` before gene ``stop`` that apply, in gene order
    (start to end, as the constructor simulates a step): a list of (gene
    position, action, agent, facts before, values before), and the facts
    and values after them (read-only: ``replays`` shares them)."""
    genes = np.asarray(row[:stop])
    at = np.flatnonzero(genes > 0)   # inactive and delay genes change no state
    active = genes[at]
    key = active.tobytes()
    hit = None if replays is None else replays.get(key)
    if hit is None:
        hit = _replay_active(con, enc, active)
        if replays is not None:
            replays.put(key, hit)
    steps, state, values = hit
    return [(int(at[i]), a, ag, f, v) for i, a, ag, f, v in steps], state, values


def _replay_active(con, enc: Encoding, active: np.ndarray):
    """:func:`_replay` of active genes alone, each step's position its index
    among them."""
    state, values = con.init.copy(), con.init_values.copy()
    n_agents, cur = enc.n_agents, -1
    steps = []
    for j, gene in enumerate(active.tolist()):
        if gene <= n_agents:
            cur = gene - 1
            continue
        if cur < 0:
            continue
        a = int(enc.bind[gene - n_agents - 1, cur])
        if a >= 0 and con.applicable(a, state, values):
            steps.append((j, a, cur, _frozen(state), _frozen(values)))
            con.apply(a, state, values)
    return steps, _frozen(state), _frozen(values)


def _frozen(x: np.ndarray) -> np.ndarray:
    """A read-only copy of ``x``."""
    y = x.copy()
    y.flags.writeable = False
    return y


def _short(con, enc: Encoding, row: np.ndarray, fail: np.ndarray, rng: np.random.Generator,
           memo: dict, replays: Replays | None):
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
        steps, state, values = _replay(con, enc, row, pos, replays)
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
    steps, state, values = _replay(con, enc, row, len(row), replays)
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
                 room: int | None = None, replays: Replays | None = None) -> np.ndarray | None:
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
    it cannot add one); ``replays``: the run's :class:`Replays`."""
    short = _short(con, enc, row, fail, rng, {} if memo is None else memo, replays)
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


def repeat_rows(out: np.ndarray, g: np.ndarray, rows: np.ndarray, found: Findings, *,
                 rng: np.random.Generator, enc: Encoding, achievers: Achievers,
                 compiled, keep_width: bool) -> np.ndarray:
    """``out`` with each of ``rows`` replaced by :func:`repeat_genes` of
    the original row ``g[r]`` where that finds a shortfall: within the
    row's inactive genes when ``keep_width``, else widened with inactive
    genes to the longest."""
    con, replays = _simulation(achievers, compiled, enc)
    new = {}
    for r in rows.tolist():
        x = repeat_genes(con, enc, np.asarray(g[r]), found.fail[r], rng=rng,
                         memo=achievers.memo.setdefault("movable", {}),
                         room=int((g[r] == 0).sum()) if keep_width else None,
                         replays=replays)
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
