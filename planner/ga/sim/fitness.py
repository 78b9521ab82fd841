"""The fitness of a whole population (the paper's section V), at once.

:func:`prepare` builds a :class:`FitnessModel` once per run (encoding,
padded arrays, weights, scales); :func:`evaluate` simulates the chosen rows
of a population with the compiled kernel (:mod:`planner.ga.sim.kernel`) and
combines the two levels of the paper's fitness:

- *agent plan level*: unsatisfied preconditions (start conditions) and
  postconditions (over-all and end conditions; in a durative task's snap
  walk also the end conditions that fail when the end happens and the
  over-all conditions broken while the action runs) of each decoded step,
  and the agent's finish time ``A_i`` from the walk's schedule;
- *mission plan level*: unsatisfied goal atoms, no agent gene, task genes
  before the first agent gene, task genes the segment's agent cannot do,
  agents whose plan contributes nothing; awards for a feasible plan and for
  every contributing agent.

The paper's "more agents used than available" cannot arise: agent genes
are bounded by the number of agent objects, and a repeated agent gene
continues that agent's plan.  Its "agent plan without a main task" is the
soft ``idle_agent`` term (writes no goal atom and nothing another agent
later reads): a valid PDDL plan may contain such an agent, so it does not
count against feasibility.

``cost = w_t * f(t) / time_scale + w_e * f(e) / energy_scale + P + idle - D``
with ``f(t) = max_i A_i + W_k * sum_i A_i`` (eq. 2) and ``f(e) = sum_i E_i``
(eq. 3); lower is better.  Beyond the paper, ``P`` also counts a goal atom held
while one reasonably ordered before it is false (:class:`Premature`): such
a row must undo it, so the goal count does not reward it.  ``feasible``
means every penalty is zero, i.e. the
decoded plan is valid under :mod:`planner.grounding.semantics`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from planner.ga import constrained
from planner.ga.sim import kernel, restated
from planner.ga.sim.compiled import CompiledTask, compile_task
from planner.ga.sim.compiled22 import ext_bundle
from planner.ga.sim.kernel22 import Ext
from planner.ga.config import GAConfig
from planner.ga.encoding import Encoding, decode
from planner.ga.sim.lanes import Lanes
from planner.ga.sim.memo import FitnessMemo
from planner.ga.sim.orders import goal_orders
from planner.ga.sim.simulate import simulate
from planner.grounding.conditional import split_conditional_effects
from planner.grounding.task import TOTAL_TIME, GroundTask

COUNT_NAMES = ("precondition", "postcondition", "goal", "no_agent", "orphan", "unbound",
               "end", "invariant", "idle_agent", "applied", "agents_used", "agents_useful")


@dataclass(frozen=True, eq=False)
class FitnessModel:
    """Everything the fitness needs, built once by :func:`prepare`."""

    task: GroundTask
    encoding: Encoding
    compiled: CompiledTask
    objective: str          # resolved: makespan | energy | weighted
    w_time: float
    w_energy: float
    time_scale: float
    energy_scale: float
    eps: float              # schedule separation used in the kernel
    config: GAConfig
    goal_mask: np.ndarray   # bool[F + N]
    bundles: tuple = ()     # the kernel's Conditions, Effects, Timing, Goal
    joint: kernel.Joint | None = None   # joint tasks and delay genes (the walk's own)
    no_snapshots: kernel.Snapshots | None = None   # placeholders when nothing is recorded
    ext: Ext | None = None  # the PDDL 2.2 tables, else None (the plain kernel)
    # the threads that walk a batch (planner.ga.sim.lanes)
    lanes: Lanes = field(default_factory=lambda: Lanes(1))
    # the goal atoms' reasonable orders (planner.ga.sim.orders), None when none
    premature: "Premature | None" = None
    # PDDL 3 goal preferences, priced in the metric's energy term, None when none
    soft: "SoftGoals | None" = None
    # the results of the chromosomes walked (planner.ga.sim.memo): each model its
    # own, also a dataclasses.replace'd one (other arrays, other results)
    memo: FitnessMemo = field(init=False, repr=False, default_factory=FitnessMemo)
    # per row's active genes, the hard PDDL 3 constraints it breaks and the
    # constraint preferences' price (planner.ga.constrained)
    broken: dict = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        self.memo.reserve(kernel.N_COUNTS, self.compiled.num_facts, self.encoding.n_agents)


@dataclass(frozen=True, eq=False)
class SoftGoals:
    """The PDDL 3 goal preferences as arrays over a population's final
    facts: a preference instance is violated when none of its conjunctions
    holds, and each violation costs what the metric pays for it (the
    coefficient of its counter in ``energy_coef``: positive for a
    ``minimize`` metric, a ``maximize`` metric negated), added to the
    energy term as if the plan's last step had paid it.

    pos, neg: float32[F, C], conjunction c needs fact f true (false).
    need: float32[C], the number of facts conjunction c needs true.
    of: float32[C, G], conjunction c is an alternative of instance g.
    price: float64[G], what violating instance g costs.
    Conjunctions with numeric conditions are left out (none in the IPC
    files): an instance that has only such conjunctions counts as violated.
    """

    pos: np.ndarray
    neg: np.ndarray
    need: np.ndarray
    of: np.ndarray
    price: np.ndarray

    def cost(self, final: np.ndarray) -> np.ndarray:
        """float64[P]: the price of the goal preferences each row of
        ``final`` (bool[P, F]) violates."""
        f = final.astype(np.float32)
        holds = ((f @ self.pos) >= self.need) & ((f @ self.neg) == 0)
        kept = (holds.astype(np.float32) @ self.of) > 0
        return (~kept).astype(np.float64) @ self.price


def soft_goals(task: GroundTask, comp: CompiledTask) -> SoftGoals | None:
    """The :class:`SoftGoals` of ``task``'s goal preferences, None when it has
    none that the metric prices."""
    prefs = task.preferences
    if prefs is None:
        return None
    goals = [g for g in prefs.goal if g.counter >= 0 and comp.energy_coef[g.counter] != 0]
    if not goals:
        return None
    conj = [(gi, c) for gi, g in enumerate(goals) for c in g.condition if not c.numeric]
    F, C, G = comp.num_facts, len(conj), len(goals)
    pos = np.zeros((F, C), dtype=np.float32)
    neg = np.zeros((F, C), dtype=np.float32)
    of = np.zeros((C, G), dtype=np.float32)
    for k, (gi, c) in enumerate(conj):
        pos[c.pos, k] = 1.0
        neg[c.neg, k] = 1.0
        of[k, gi] = 1.0
    price = np.array([comp.energy_coef[g.counter] for g in goals], dtype=np.float64)
    return SoftGoals(pos, neg, pos.sum(axis=0), of, price)


@dataclass(frozen=True, eq=False)
class Premature:
    """The goal atoms held too early: ``facts`` (int64[G']) are goal atoms
    that some other goal atom is reasonably ordered before, ``before``
    (float32[G'', G']) says which of ``firsts`` (int64[G'']) come before
    each.  A row that holds one of ``facts`` while one of its ``firsts``
    is false must undo it (:mod:`planner.ga.sim.orders`): its goal count
    should not reward it."""

    facts: np.ndarray
    firsts: np.ndarray
    before: np.ndarray

    def count(self, final: np.ndarray) -> np.ndarray:
        """int64[P]: the goal atoms each row of ``final`` (bool[P, F]) holds too early."""
        missing = (~final[:, self.firsts]).astype(np.float32)
        return (final[:, self.facts] & (missing @ self.before > 0)).sum(axis=1)


def premature_goals(task: GroundTask, comp: CompiledTask, config: GAConfig) -> Premature | None:
    """The :class:`Premature` table of a conjunctive goal, None when its
    atoms have no reasonable order (or ``config.p_premature`` is 0)."""
    if config.p_premature <= 0 or len(task.goal) != 1 or len(task.goal[0].pos) < 2:
        return None
    goals = np.asarray(task.goal[0].pos, dtype=np.int64)
    order = goal_orders(comp, goals)
    if not order.any():
        return None
    firsts, facts = np.nonzero(order.any(axis=1))[0], np.nonzero(order.any(axis=0))[0]
    return Premature(goals[facts], goals[firsts],
                     np.ascontiguousarray(order[np.ix_(firsts, facts)], dtype=np.float32))


@dataclass(frozen=True, eq=False)
class Fitness:
    """Fitness of P individuals (row i = individual i).

    cost: float64[P], lower is better.  penalty: float64[P], hard penalties
    (0 = feasible).  feasible: bool[P].  counts: int32[P, 10], columns
    :data:`COUNT_NAMES`.  makespan, sum_agent_time, energy: float64[P] raw
    cost terms (time units of the domain; energy in the energy measure).
    fail: int32[P, 4], (gene position, kind, fact, agent) of the first
    failing task gene (position -1 if none; kinds in :mod:`kernel`).
    final_facts: bool[P, F], the state after the decoded plan.
    fail_facts: bool[P, F], the state before the first failing step (the
    final state when none fails).  agent_end: float64[P, n_agents], each
    agent's finish time ``A_i`` (the makespan is their maximum).
    """

    cost: np.ndarray
    penalty: np.ndarray
    feasible: np.ndarray
    counts: np.ndarray
    makespan: np.ndarray
    sum_agent_time: np.ndarray
    energy: np.ndarray
    fail: np.ndarray
    final_facts: np.ndarray
    fail_facts: np.ndarray
    agent_end: np.ndarray

    def __len__(self) -> int:
        return len(self.cost)

    def take(self, idx: np.ndarray) -> "Fitness":
        """The fitness of rows ``idx`` (a copy)."""
        return Fitness(*(getattr(self, f)[idx] for f in FIELDS))

    def count(self, name: str) -> np.ndarray:
        return self.counts[:, COUNT_NAMES.index(name)]


FIELDS = ("cost", "penalty", "feasible", "counts", "makespan", "sum_agent_time", "energy",
           "fail", "final_facts", "fail_facts", "agent_end")


def resolve_objective(task: GroundTask, config: GAConfig) -> str:
    """The objective "auto" stands for (see :class:`GAConfig`)."""
    if config.objective != "auto":
        return config.objective
    m = task.metric
    if m is not None:
        idx = m.expr.index.tolist()
        if TOTAL_TIME in idx:
            return "makespan" if all(i == TOTAL_TIME for i in idx) else "weighted"
        if idx:
            return "energy"
    if config.energy_fluent is not None:
        return "energy"
    return "makespan" if task.durative else "energy"


def initial_durations(c: CompiledTask) -> np.ndarray:
    """float64[A]: each action's duration evaluated at the initial state."""
    vals = np.append(c.init_values, np.nan)
    coef = np.where(c.dur_idx >= 0, c.dur_coef, 0.0)
    x = np.where(c.dur_idx >= 0, vals[np.maximum(c.dur_idx, 0)], 0.0)
    return c.dur_const + (coef * np.nan_to_num(x)).sum(axis=1)


def _init_energy(c: CompiledTask) -> np.ndarray:
    if c.energy_is_duration:
        return initial_durations(c)
    vals = np.nan_to_num(np.append(c.init_values, 0.0))
    A = c.neff_fluent.shape[0]
    out = np.zeros(A)
    for a in range(A):
        for s in range(2):
            for k in range(c.neff_n[a, s]):
                j = c.neff_fluent[a, s, k]
                idx = c.neff_idx[a, s, k]
                rhs = c.neff_const[a, s, k] + float(
                    (c.neff_coef[a, s, k][idx >= 0] * vals[idx[idx >= 0]]).sum())
                op = c.neff_op[a, s, k]
                delta = (rhs - vals[j] if op == kernel.EFF_ASSIGN else rhs
                         if op == kernel.EFF_INCREASE else -rhs if op == kernel.EFF_DECREASE
                         else 0.0)
                out[a] += c.energy_coef[j] * delta
    return out


def _scale(x: np.ndarray) -> float:
    x = np.abs(x[np.isfinite(x)])
    x = x[x > 1e-12]
    return float(x.mean()) if len(x) else 1.0


def prepare(task: GroundTask, config: GAConfig, encoding: Encoding | None = None) -> FitnessModel:
    """Build the fitness model of ``task`` (encoding, arrays, scales).

    Conditional effects are compiled into action variants first
    (:func:`split_conditional_effects`): ``model.task`` is that split task,
    the one every action index of the GA refers to (and a given
    ``encoding`` must be built on it).
    """
    task = split_conditional_effects(constrained.search_goal(task))
    enc = encoding if encoding is not None else restated.encoding(task, config.agent_type)
    comp = restated.lookup(task, (config.energy_fluent,))   # a re-plan's restated task
    if comp is None:
        comp = compile_task(task, config.energy_fluent)
        restated.keep(task, (config.energy_fluent,), comp)
    objective = resolve_objective(task, config)
    w_t, w_e = {"makespan": (1.0, 0.0), "energy": (0.0, 1.0),
                "weighted": (config.w_time, config.w_energy)}[objective]
    ts = config.time_scale if config.time_scale is not None else _scale(initial_durations(comp))
    es = config.energy_scale if config.energy_scale is not None else _scale(_init_energy(comp))
    F, N = comp.num_facts, comp.num_fluents
    goal_mask = np.zeros(F + N, dtype=np.bool_)
    for g in task.goal:
        goal_mask[g.pos] = True
        goal_mask[g.neg] = True
        for nc in g.numeric:
            goal_mask[F + nc.expr.index[nc.expr.index >= 0]] = True
    if task.preferences is not None:
        # an agent that makes a goal preference's fact true (or false) is not idle
        for g in task.preferences.goal:
            for c in g.condition:
                goal_mask[c.pos] = True
                goal_mask[c.neg] = True
    eps = config.epsilon if task.durative else 0.0
    return FitnessModel(task, enc, comp, objective, w_t, w_e, ts, es, eps, config, goal_mask,
                        _bundles(comp, goal_mask),
                        kernel.joint(_agents(enc), enc.delays, enc.n_agents) if enc.joint else None,
                        _snapshots(comp, enc, 0), ext_bundle(task, comp),
                        Lanes(config.threads), premature_goals(task, comp, config),
                        soft_goals(task, comp))


def _agents(enc: Encoding) -> np.ndarray:
    """int32[A, K]: the agents each action names (its lead first)."""
    return enc.action_agents if enc.action_agents is not None else enc.action_agent[:, None]


def _bundles(c: CompiledTask, goal_mask: np.ndarray) -> tuple:
    """The kernel's named bundles of the task's arrays."""
    return (kernel.Conditions(c.cond_pos, c.cond_neg, c.ncond_idx, c.ncond_coef, c.ncond_const,
                              c.ncond_op, c.ncond_n),
            kernel.Effects(c.add, c.delete, c.neff_fluent, c.neff_op, c.neff_idx, c.neff_coef,
                           c.neff_const, c.neff_n, c.energy_coef),
            kernel.Timing(c.dur_idx, c.dur_coef, c.dur_const, c.reads, c.writes, c.soft,
                          c.parts, c.overlap),
            kernel.Goal(c.goal_pos, c.goal_neg, c.goal_nidx, c.goal_ncoef, c.goal_nconst,
                        c.goal_nop, c.goal_nn, goal_mask))


def _snapshots(model_task: CompiledTask, enc: Encoding, L: int) -> kernel.Snapshots:
    return kernel.snapshots(model_task.num_facts, len(model_task.init_values), enc.n_agents, L)


#: the most (genes + 1) x (facts + fluents) cells whose snapshots evaluate_near keeps
#: (about 37 bytes a cell): past it, plain walks (the same results); bounds a
#: large task's memory (docs/tuning.md#the-simulation-kernels)
SNAPSHOT_CELLS = 1_500_000


def evaluate_near(model: FitnessModel, x: np.ndarray, pop: np.ndarray) -> Fitness:
    """:func:`evaluate` of ``pop``, whose rows are edits of the chromosome
    ``x`` (the local search's neighbours): ``x`` is simulated first, its
    state before every gene kept, and each row's walk starts from the state
    before its first gene that differs from ``x``.  Same result, about half
    the work, since an edit at gene j leaves the walk up to j unchanged."""
    pop = np.ascontiguousarray(pop, dtype=np.int32)
    x = np.asarray(x, dtype=np.int32)
    W = max(pop.shape[1], len(x))
    c = model.compiled
    if len(pop) < 2 or (W + 1) * (c.num_facts + len(c.init_values)) > SNAPSHOT_CELLS:
        return evaluate(model, pop)
    both = np.zeros((len(pop) + 1, W), dtype=np.int32)
    both[0, :len(x)] = x
    both[1:, :pop.shape[1]] = pop
    diff = both[1:] != both[0]
    start = np.concatenate([[0], np.where(diff.any(axis=1), diff.argmax(axis=1), W)])
    f = evaluate(model, both, start=start.astype(np.int32), record=0)
    return f.take(np.arange(1, len(both)))


def evaluate(model: FitnessModel, pop: np.ndarray, rows: np.ndarray | None = None,
             base: Fitness | None = None, *, start: np.ndarray | None = None,
             record: int = -1) -> Fitness:
    """The fitness of population ``pop`` (int32[P, L]).

    Only ``rows`` are simulated (all when None); the other rows are copied
    from ``base`` (the caller's already known fitness of identical rows).
    ``start`` and ``record``: see :func:`evaluate_near`.  Of ``rows``, those
    the model's memo knows are copied from it, and a row equal to an earlier
    one is copied from that one; the rows walked are kept in the memo (the
    same results, fewer walks: :mod:`planner.ga.sim.memo`).
    """
    pop = np.ascontiguousarray(pop, dtype=np.int32)
    P = pop.shape[0]
    if rows is None:
        rows = np.arange(P, dtype=np.int64)
        base = None
    rows = np.asarray(rows, dtype=np.int64)
    if base is not None:
        counts = base.counts.copy()
        makespan = base.makespan.copy()
        sat = base.sum_agent_time.copy()
        energy = base.energy.copy()
        fail = base.fail.copy()
        final = base.final_facts.copy()
        ffacts = base.fail_facts.copy()
        ends = base.agent_end.copy()
    else:
        counts, makespan, sat, energy, fail, final, ffacts, ends = _raw(model, P)
    raw = (counts, makespan, sat, energy, fail, final, ffacts, ends)
    memo = model.memo
    look = rows if record < 0 else rows[rows != record]   # the recorded base is walked
    known, slots, todo, same, keys = memo.split(memo.keys_of(pop, look), look)
    memo.recall(raw, known, slots)
    rows = todo if record < 0 else np.concatenate([rows[rows == record], todo])
    if len(rows):
        _walk(model, pop, rows, kernel.Out(*raw),
              start if start is not None else np.zeros(P, dtype=np.int32), record)
    for a in raw:
        a[same[0]] = a[same[1]]
    memo.keep(raw, todo, keys)
    fit = combine(model, counts, makespan, sat, energy, fail, final, ffacts, ends)
    if constrained.judged(model.task):
        fit = _with_constraints(model, pop, fit)
    return fit


def _with_constraints(model: FitnessModel, pop: np.ndarray, fit: Fitness) -> Fitness:
    """``fit`` with each row's broken hard PDDL 3 constraints counted as
    unmet goal atoms and its broken constraint and ``over all`` preferences
    priced (:mod:`planner.ga.constrained`)."""
    broken = np.zeros(len(pop))
    price = np.zeros(len(pop))
    # the feasible rows only (every step applies, the search's goal holds):
    # the others are penalised already, and walking each one's trajectory
    # costs a kernel walk and a Python pass (most of a generation when every
    # row was judged: docs/design.md)
    rows = np.flatnonzero(fit.feasible)
    if len(rows):
        # the active genes alone: rows that differ only in where their
        # inactive genes sit walk the same steps (storage-time-constraints 1,
        # 300 generations: 220 trajectories judged where 775 were); each
        # row's active genes moved to its front at once, in order, so that
        # a key is a slice (a Python pass per row is most of the post-pass
        # when few rows are new: bench/bench_constraints.py)
        sub = pop[rows]
        active = sub != 0
        packed = np.take_along_axis(sub, np.argsort(~active, axis=1, kind="stable"), axis=1)
        found = []
        for k, n in enumerate(active.sum(axis=1).tolist()):
            key = packed[k, :n].tobytes()
            got = model.broken.get(key)
            if got is None:
                got = model.broken[key] = constrained.broken_counts(
                    model.task, _feasible_steps(model, sub[k]), model.compiled.energy_coef)
            found.append(got)
        broken[rows], price[rows] = np.array(found).T
    if not broken.any() and not price.any():
        return fit
    counts = fit.counts.copy()
    counts[:, kernel.C_GOAL] += np.ceil(broken).astype(counts.dtype)
    extra = model.config.p_goal * broken
    cost = fit.cost + extra + model.w_energy * price / model.energy_scale
    return dataclasses.replace(fit, cost=cost, penalty=fit.penalty + extra,
                               feasible=fit.feasible & (broken == 0), counts=counts)


def _walk(model: FitnessModel, pop: np.ndarray, rows: np.ndarray, out: kernel.Out,
          start: np.ndarray, record: int) -> None:
    """The kernel's walk of ``rows`` into ``out``, on the model's lanes.  A
    recorded base row is walked first, alone: the others restore its
    snapshots."""
    c, L = model.compiled, pop.shape[1]
    snap = _snapshots(c, model.encoding, L) if record >= 0 else model.no_snapshots

    def walk(part: np.ndarray, record: int = -1) -> None:
        _rows(model, pop, part, out, start, record, snap, _work(model, L))

    if record >= 0:
        first = rows == record
        walk(rows[first], record)
        rows = rows[~first]
    model.lanes.run(walk, rows)


def _raw(model: FitnessModel, P: int) -> tuple[np.ndarray, ...]:
    """Fresh arrays of :class:`kernel.Out` for ``P`` rows."""
    c = model.compiled
    return (np.zeros((P, kernel.N_COUNTS), dtype=np.int32), np.zeros(P), np.zeros(P),
            np.zeros(P), np.zeros((P, 4), dtype=np.int32),
            np.zeros((P, c.num_facts), dtype=np.bool_), np.zeros((P, c.num_facts), dtype=np.bool_),
            np.zeros((P, model.encoding.n_agents)))


def _rows(model: FitnessModel, pop: np.ndarray, part: np.ndarray, out: kernel.Out,
          start: np.ndarray, record: int, snap: kernel.Snapshots, w: kernel.Work) -> None:
    """One kernel call: ``part`` of ``pop`` walked with room ``w``."""
    c = model.compiled
    kernel.evaluate_rows(pop, part, model.encoding.bind, c.init, c.init_values, c.durative,
                         c.energy_is_duration, model.eps, *model.bundles, out, start,
                         record, snap, w, _joint_room(model.joint), _ext_room(model.ext))


def _joint_room(joint: kernel.Joint | None) -> kernel.Joint | None:
    """``joint`` with a ``lane`` of its own (each walk writes it), None
    without joint tasks."""
    return None if joint is None else joint._replace(lane=np.zeros_like(joint.lane))


def _ext_room(ext: Ext | None) -> Ext | None:
    """``ext`` with scratch arrays of its own: the PDDL 2.2 stages write
    ``saved`` and ``cand``, so each walk (each lane) gets its own; the
    tables are shared, read only."""
    if ext is None:
        return None
    return ext._replace(saved=np.zeros_like(ext.saved), cand=np.zeros_like(ext.cand))


def _work(model: FitnessModel, L: int) -> kernel.Work:
    """The kernel's room for walking ``L``-gene rows (:func:`kernel.work`):
    one per walk, so that lanes never share one."""
    c, eff = model.compiled, model.bundles[1]
    return kernel.work(c.init.shape[0], c.init_values.shape[0], L, model.encoding.bind.shape[1],
                       max(eff.fluent.shape[2], 1), eff.add.shape[2] + eff.delete.shape[2])


def combine(model: FitnessModel, counts, makespan, sat, energy, fail, final,
            fail_facts, agent_end) -> Fitness:
    """Weigh the raw terms into the cost of eq. 5."""
    cfg = model.config
    k = counts.astype(np.float64)
    # an end condition that fails and an invariant broken are postconditions
    post = k[:, kernel.C_POST] + k[:, kernel.C_END] + k[:, kernel.C_INV]
    penalty = (cfg.p_precondition * k[:, kernel.C_PRE] + cfg.p_postcondition * post
               + cfg.p_goal * k[:, kernel.C_GOAL] + cfg.p_no_agent * k[:, kernel.C_NO_AGENT]
               + cfg.p_orphan * k[:, kernel.C_ORPHAN] + cfg.p_unbound * k[:, kernel.C_UNBOUND])
    if model.premature is not None:
        # a goal atom held before one ordered before it is as good as missing
        penalty = penalty + cfg.p_premature * model.premature.count(final)
    feasible = counts[:, :kernel.N_HARD].sum(axis=1) == 0
    priced = energy
    if model.soft is not None:
        # the goal preferences violated at the end, priced by the metric (not
        # kept in Fitness.energy, which the memo and a later combine reuse raw)
        priced = energy + model.soft.cost(final)
    f_t = makespan + cfg.w_agents * sat
    obj = model.w_time * f_t / model.time_scale + model.w_energy * priced / model.energy_scale
    award = cfg.award_feasible * feasible + cfg.award_agent * k[:, kernel.C_USEFUL]
    cost = obj + penalty + cfg.p_idle_agent * k[:, kernel.C_IDLE] - award
    return Fitness(cost, penalty, feasible, counts, makespan, sat, energy, fail, final,
                   fail_facts, agent_end)


def applied_steps(model: FitnessModel, chromosome: np.ndarray) -> tuple[tuple[int, ...],
                                                                         tuple[int, ...]]:
    """The applied steps of ``chromosome`` (grounded actions, agents) as the
    kernel walks it, for a PDDL 2.2 task (``model.ext``), whose timed
    literals and derived facts the readable oracle
    (:func:`planner.ga.sim.simulate.simulate`) does not model: the failing genes
    are made inactive one by one (a failing step changes no state), then
    the rest decode to the applied steps."""
    row = np.array(chromosome, dtype=np.int32)[None, :]
    for _ in range(row.shape[1] + 1):
        f = evaluate(model, row)
        j = int(f.fail[0, 0])
        if j < 0:
            break
        row[0, j] = 0
    steps = [s for s in decode(model.encoding, row[0]) if s.agent >= 0 and s.action >= 0]
    return tuple(s.action for s in steps), tuple(s.agent for s in steps)


@dataclass(frozen=True)
class TimedSteps:
    """A chromosome's applied steps: grounded actions, agents and, for a
    durative task, the start times and durations the snap walk gave them,
    in the order their starts were walked (the written plan's times:
    :mod:`planner.ga.sim.snap`); None for an instantaneous task, whose plan
    is its sequence."""

    actions: tuple[int, ...]
    agents: tuple[int, ...]
    start: tuple[float, ...] | None = None
    duration: tuple[float, ...] | None = None


def steps_of(model: FitnessModel, chromosome: np.ndarray) -> TimedSteps:
    """The applied steps of ``chromosome``: timed by the kernel's walk for a
    durative task (:func:`timed_steps`), else the readable oracle's, or the
    kernel's for a PDDL 2.2 task (:func:`applied_steps`)."""
    if model.compiled.durative:
        return timed_steps(model, chromosome)
    if model.ext is not None:
        return TimedSteps(*applied_steps(model, chromosome))
    sim = simulate(model.task, model.encoding, chromosome)
    return TimedSteps(sim.actions, sim.agents)


def _feasible_steps(model: FitnessModel, chromosome: np.ndarray) -> TimedSteps:
    """:func:`steps_of` a feasible row: every task gene applies, so an
    instantaneous task's steps are its decoded ones (no walk of the readable
    oracle, most of the post-pass's time on rovers-preferences-qualitative)."""
    if model.compiled.durative or model.ext is not None:
        return steps_of(model, chromosome)
    steps = [s for s in decode(model.encoding, chromosome) if s.agent >= 0 and s.action >= 0]
    return TimedSteps(tuple(s.action for s in steps), tuple(s.agent for s in steps))


def timed_steps(model: FitnessModel, chromosome: np.ndarray) -> TimedSteps:
    """The applied steps of ``chromosome`` of a durative task with their
    times: one walk of the kernel, which keeps each gene's start and
    duration (``Work.g_time``)."""
    if not model.compiled.durative:
        raise ValueError("timed_steps: an instantaneous task's steps are sequential")
    row = np.ascontiguousarray(np.asarray(chromosome, dtype=np.int32)[None, :])
    w = _work(model, row.shape[1])
    w.g_time.fill(-1.0)
    _rows(model, row, np.zeros(1, dtype=np.int64), kernel.Out(*_raw(model, 1)),
          np.zeros(1, dtype=np.int32), -1, model.no_snapshots, w)
    steps = [s for s in decode(model.encoding, row[0])
             if s.agent >= 0 and s.action >= 0 and w.g_time[s.position, 0] >= 0]
    return TimedSteps(tuple(s.action for s in steps), tuple(s.agent for s in steps),
                      tuple(float(w.g_time[s.position, 0]) + 0.0 for s in steps),
                      tuple(float(w.g_time[s.position, 1]) for s in steps))
