"""Local search on one chromosome: the polishing step of the genetic planner.

The GA finds a feasible plan early and then improves it slowly: a plan that
makes a detour (``goto a b``, ``goto b c`` where ``goto a c`` would do) or
carries a step that does nothing for the goal costs makespan, but no single
random mutation removes it without breaking the plan.  :func:`polish` is a
best-improvement hill climb over small, plan-preserving edits, evaluated
all at once with the fitness kernel (one population of neighbours per
round, each walked from the chromosome's recorded state before its first
edited gene: :func:`planner.ga.fitness.evaluate_near`)::

    x <- the chromosome (inactive genes dropped)
    repeat until no neighbour is better (or max_rounds):
        neighbours(x) =
            drop one active gene                         (a redundant step)
            drop two consecutive task genes of one agent (there and back)
            replace a task gene by a task of its schema and agent whose
                arguments differ in one place (Encoding.retargets)
                                                          (another target)
            drop a task gene and re-aim the agent's next one, where the
                dropped step fed it                       (cut a detour)
            swap two consecutive task genes of one agent  (another order,
                                                           other overlaps)
            two agents trade their whole plans            (heterogeneous
                                                           agents: speeds)
        y <- the feasible neighbour of lowest cost
        if cost(y) < cost(x): x <- y else stop
    then kicks: main tasks handed to other agents, one or two at a time
    (with the steps that use what they made), repaired, one start per new
    assignment of the main tasks, cleaned up, the cheapest climbed again

The kicks are what re-balance a plan among heterogeneous agents: the
makespan is the last agent's finish, and a local optimum of the climb is
usually an assignment in which that agent cannot shed a task without
another agent first shedding one of its own.

Only feasible neighbours are taken, and the cost is the GA's own (eq. 2-5),
so the result is never worse, by the GA's measure, than its input, and it
is a plan the fitness calls valid; the planner validates the scheduled plan
before reporting it in any case.
"""

from __future__ import annotations

import numpy as np

from planner.ga import kernel, mutation
from planner.ga.fitness import Fitness, FitnessModel, evaluate, evaluate_near


def _segments(enc, genes: np.ndarray) -> np.ndarray:
    """int32[L]: the agent of each gene's segment (-1 before the first agent
    gene; agent genes get their own agent)."""
    out = np.full(len(genes), -1, dtype=np.int32)
    agent = -1
    for j, g in enumerate(genes.tolist()):
        if 0 < g <= enc.n_agents:
            agent = g - 1
        out[j] = agent
    return out


def neighbours(model: FitnessModel, genes: np.ndarray, far: bool = False,
               cleanup: bool = False) -> np.ndarray:
    """The neighbours of an active-genes-only chromosome ``genes`` (int32[L])
    as a population int32[M, L] (shorter ones padded with inactive genes).
    With ``far``, also, across the agent's other steps: drop a task gene
    and replace the agent's next task gene *of the same kind* (a schema
    with the same parameter types: another move) by a similar task (a
    detour cut, e.g. the return move of a transferred task), and drop it
    together with any later task gene of that kind (there and back).
    ``cleanup`` keeps only the drops and detour cuts (no retargets, swaps
    or trades): what a repaired transfer needs before its cost means much."""
    enc = model.encoding
    nA = enc.n_agents
    L = len(genes)
    seg = _segments(enc, genes)
    is_task = genes > nA
    schema = enc.task_schema
    bind = enc.bind
    # each neighbour as (drop, drop, set position, set value, set position,
    # set value), -1 = none: built at once below
    spec: list[tuple[int, int, int, int, int, int]] = []

    # the next task gene of the same agent after each task gene
    nxt = np.full(L, -1, dtype=np.int64)
    last: dict[int, int] = {}
    for j in range(L - 1, -1, -1):
        if is_task[j] and seg[j] >= 0:
            nxt[j] = last.get(int(seg[j]), -1)
            last[int(seg[j])] = j
    # the next task gene of the same agent and schema (the next move of a
    # mover, however many other tasks lie between): a longer detour to cut
    # (kind: the schema's parameter types, so that two move schemas such as
    # goto-below-surface and goto-above-surface count as one)
    nsame = np.full(L, -1, dtype=np.int64)
    later: dict[int, list[int]] = {}
    if far:
        kinds = [tuple(tuple(t) for _, t in p) for p in model.task.schema_parameters]
        kind = [kinds[int(schema[int(g) - nA - 1])] if g > nA else None for g in genes.tolist()]
        lastk: dict[tuple, int] = {}
        for j in range(L - 1, -1, -1):
            if is_task[j] and seg[j] >= 0:
                key = (int(seg[j]), kind[j])
                nsame[j] = lastk.get(key, -1)
                lastk[key] = j
                k = nsame[j]
                later[j] = []
                while k >= 0:
                    later[j].append(int(k))
                    k = nsame[k]
    alts: dict[tuple[int, int], np.ndarray] = {}
    comp = model.compiled

    def action(j: int) -> int:
        return int(bind[int(genes[j]) - nA - 1, seg[j]]) if is_task[j] and seg[j] >= 0 else -1

    made: dict[int, set[int]] = {}
    needs: dict[int, set[int]] = {}

    def feeds(j: int, k: int) -> bool:
        """Does step j establish a fact step k starts from (so that with j
        gone, k must start elsewhere: a detour cut)?"""
        a, b = action(j), action(k)
        if a < 0 or b < 0:
            return True
        if a not in made:
            adds, dels = comp.add[a].ravel(), comp.delete[a].ravel()
            made[a] = set(adds[adds >= 0].tolist()) - set(dels[dels >= 0].tolist())
        if b not in needs:
            pre = comp.cond_pos[b, 0]
            needs[b] = set(pre[pre >= 0].tolist())
        return not made[a].isdisjoint(needs[b])

    def alternatives(j: int) -> np.ndarray:
        t, ag = int(genes[j]) - nA - 1, int(seg[j])
        key = (t, ag)
        if key not in alts:
            near = enc.retargets[t]
            alts[key] = near[bind[near, ag] >= 0] + nA + 1
        return alts[key]

    for j in range(L):
        spec.append((j, -1, -1, 0, -1, 0))
        if not is_task[j] or seg[j] < 0:
            continue
        k = int(nxt[j])
        for g in alternatives(j) if not cleanup else ():
            spec.append((-1, -1, j, g, -1, 0))
        if k >= 0:
            spec.append((j, k, -1, 0, -1, 0))
            if not cleanup:
                spec.append((-1, -1, j, int(genes[k]), k, int(genes[j])))   # swap
            for g in alternatives(k) if feeds(j, k) else ():
                spec.append((j, -1, k, g, -1, 0))
        for k3 in later.get(j, []):
            if k3 != k:
                spec.append((j, k3, -1, 0, -1, 0))   # there and back across other steps
        k2 = int(nsame[j])
        if k2 >= 0 and k2 != k and feeds(j, k2):
            for g in alternatives(k2):
                spec.append((j, -1, k2, g, -1, 0))
    rows = [_apply_specs(genes, np.asarray(spec, dtype=np.int64).reshape(-1, 6))]
    # two agents trade their whole plans (agent genes renamed): heterogeneous
    # agents, so the faster one should take the longer tour
    used = [y for y in range(nA) if (genes == y + 1).any()] if not cleanup else []
    for x in range(nA):
        for y in range(x + 1, nA):
            if x in used or y in used:
                r = genes.copy()
                r[genes == x + 1] = y + 1
                r[genes == y + 1] = x + 1
                rows.append(r[None, :])
    return np.ascontiguousarray(np.concatenate(rows), dtype=np.int32)


def _apply_specs(genes: np.ndarray, spec: np.ndarray) -> np.ndarray:
    """int32[M, L]: ``genes`` edited by each row of ``spec`` (two drops and
    two gene settings, -1 = none; see :func:`neighbours`), dropped genes
    closed up and padded with inactive genes at the end."""
    M = len(spec)
    out = np.tile(np.asarray(genes, dtype=np.int32), (M, 1))
    rows = np.arange(M)
    for p, v in ((2, 3), (4, 5)):
        on = spec[:, p] >= 0
        out[rows[on], spec[on, p]] = spec[on, v]
    for p in (0, 1):
        on = spec[:, p] >= 0
        out[rows[on], spec[on, p]] = -1
    order = np.argsort(out < 0, axis=1, kind="stable")
    out = np.take_along_axis(out, order, axis=1)
    out[out < 0] = 0
    return out


def _climb(model: FitnessModel, x: np.ndarray, fx: Fitness, max_rounds: int,
           batch: int, far: bool = False, cleanup: bool = False,
           memo: dict | None = None) -> tuple[np.ndarray, Fitness, int]:
    """Best-improvement hill climb by :func:`neighbours` (feasible ones only).

    ``memo`` (one per :func:`polish`) maps every chromosome a climb passed
    through to where that climb ended: the climb is deterministic, and
    climbs from different starts mostly run into the same few optima, so
    the rest of such a climb is known without evaluating it."""
    evals = 0
    path = []
    for _ in range(max_rounds):
        key = (far, cleanup, x.tobytes())
        if memo is not None and key in memo:
            x, fx = memo[key]
            break
        path.append(key)
        nb = neighbours(model, x, far, cleanup)
        if len(nb) == 0:
            break
        best_cost, best_row, best_fit = float(fx.cost[0]), None, None
        for lo in range(0, len(nb), batch):
            part = nb[lo:lo + batch]
            f = evaluate_near(model, x, part)
            evals += len(part)
            cost = np.where(f.feasible, f.cost, np.inf)
            b = int(np.argmin(cost))
            if cost[b] < best_cost - 1e-9:
                best_cost, best_row, best_fit = float(cost[b]), part[b], f.take(np.array([b]))
        if best_row is None:
            break
        x = np.ascontiguousarray(best_row[best_row > 0])
        fx = best_fit
    if memo is not None:
        for key in path:
            memo[key] = (x, fx)
    return x, fx, evals


def reassigned(model: FitnessModel, genes: np.ndarray, max_block: int = 4) -> np.ndarray:
    """Chromosomes in which a block of up to ``max_block`` consecutive task
    genes of one agent is handed to another agent (appended as that agent's
    last tasks), the rest unchanged; they usually need repair (the other
    agent must first get there)."""
    enc = model.encoding
    nA = enc.n_agents
    seg = _segments(enc, genes)
    L = len(genes)
    rows = []
    for j in range(L):
        if genes[j] <= nA or seg[j] < 0:
            continue
        for k in range(j, min(L, j + max_block)):
            if genes[k] <= nA or seg[k] != seg[j]:
                break
            block = genes[j:k + 1]
            rest = np.concatenate([genes[:j], genes[k + 1:]])
            for y in range(nA):
                if y != seg[j]:
                    rows.append(np.concatenate([rest, [y + 1], block]).astype(np.int32))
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


def _dependents(model: FitnessModel, genes: np.ndarray, seg: np.ndarray, j: int) -> list[int]:
    """Positions of the later task genes of ``j``'s agent that need a fact
    only ``j``'s action makes: one it adds and neither deletes nor finds
    in the initial state (the survey's data, not the vehicle's free
    modem), so that a task moved to another agent takes them along (the
    data is sent by whoever took it)."""
    enc, c = model.encoding, model.compiled
    nA = enc.n_agents
    new = set(_new_facts(model, int(enc.bind[int(genes[j]) - nA - 1, seg[j]])).tolist())
    out = []
    for k in range(j + 1, len(genes)):
        if genes[k] <= nA or seg[k] != seg[j]:
            continue
        b = int(enc.bind[int(genes[k]) - nA - 1, seg[k]])
        if b >= 0:
            conds = c.cond_pos[b, 0]
            if new.intersection(conds[conds >= 0].tolist()):
                out.append(k)
    return out


def _main_positions(model: FitnessModel, genes: np.ndarray, seg: np.ndarray) -> list[int]:
    """Positions of the *main tasks* of ``genes``: task genes whose action,
    bound to their segment's agent, adds a goal atom (the paper's main
    tasks are the goal)."""
    enc = model.encoding
    nA = enc.n_agents
    goal = model.goal_mask[:model.compiled.num_facts]
    out = []
    for j in range(len(genes)):
        if genes[j] <= nA or seg[j] < 0:
            continue
        a = int(enc.bind[int(genes[j]) - nA - 1, seg[j]])
        if a >= 0:
            adds = model.compiled.add[a].ravel()
            if goal[adds[adds >= 0]].any():
                out.append(j)
    return out


def assignments(model: FitnessModel, pop: np.ndarray) -> list[bytes]:
    """Which agent does which *main task* (a task gene whose action adds a
    goal atom: the paper's main tasks are the goal) in each row of ``pop``
    (int32[P, L]), as a key per row: plans with the same key are the same
    local optimum up to order and detours."""
    enc = model.encoding
    nA = enc.n_agents
    pop = np.atleast_2d(np.asarray(pop, dtype=np.int32))
    idx = np.arange(pop.shape[1])
    is_agent = (pop >= 1) & (pop <= nA)
    last = np.maximum.accumulate(np.where(is_agent, idx, -1), axis=1)
    seg = np.where(last >= 0, np.take_along_axis(pop, np.maximum(last, 0), axis=1) - 1, -1)
    task = pop - nA - 1
    ok = (pop > nA) & (seg >= 0)
    act = np.where(ok, enc.bind[np.where(ok, task, 0), np.maximum(seg, 0)], -1)
    add = model.compiled.add.reshape(model.compiled.add.shape[0], -1)
    goal = model.goal_mask[:model.compiled.num_facts]
    is_main = (np.where(add >= 0, goal[np.maximum(add, 0)], False)).any(axis=1)
    main = (act >= 0) & is_main[np.maximum(act, 0)]
    code = np.where(main, pop.astype(np.int64) * (nA + 1) + seg, -1)
    return [np.unique(r[r >= 0]).tobytes() for r in code]


def transferred(model: FitnessModel,
                genes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Chromosomes in which one *main task* (a task gene whose action adds a
    goal atom: the paper's main tasks are the goal) is taken from its agent
    and appended to another agent's plan, bound to that agent, with the
    donor's later steps that use what it made (:func:`_dependents`); the
    donor agent of each row; and the facts given away (bool[M, F], see
    :func:`_settle`).  The receiver is not yet where the task is, and other
    steps of the donor may miss it: :func:`_settle` repairs both.
    Domain-independent: only the encoding's agent and task structure and
    the goal are read."""
    enc = model.encoding
    nA = enc.n_agents
    seg = _segments(enc, genes)
    F = model.compiled.num_facts
    rows, donors, given = [], [], []
    for j in _main_positions(model, genes, seg):
        t = int(genes[j]) - nA - 1
        a = int(enc.bind[t, seg[j]])
        deps = _dependents(model, genes, seg, j)
        for y in range(nA):
            if y != seg[j] and enc.bind[t, y] >= 0:
                take = [j] + [k for k in deps if enc.bind[int(genes[k]) - nA - 1, y] >= 0]
                keep = np.ones(len(genes), dtype=bool)
                keep[take] = False
                rows.append(np.concatenate([genes[keep], [y + 1], genes[take]]).astype(np.int32))
                donors.append(int(seg[j]))
                given.append(_new_facts(model, a))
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
        seg = _segments(model.encoding, genes)
        return sorted({int(a) for a, g in zip(seg.tolist(), genes.tolist())
                       if a >= 0 and g > model.encoding.n_agents})
    f = evaluate(model, np.ascontiguousarray(genes, dtype=np.int32)[None, :])
    return [int(a) for a in np.nonzero(f.agent_end[0] >= float(f.makespan[0]) - 1e-6)[0]]


def paired(model: FitnessModel, genes: np.ndarray,
           critical: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Chromosomes in which two main tasks (see :func:`transferred`) move
    at once, their donor agents (int32[M, 2], -1 padded) and the facts
    given away (bool[M, F]): a main task
    of a critical agent goes to another agent and one of that agent's main
    tasks comes back (a trade), or two main tasks of a critical agent go to
    two different other agents.  Each moved task is appended to its
    receiver's plan; :func:`_settle` repairs the rest.  These are the
    re-assignments a single transfer cannot reach without first making the
    plan worse (the receiver is already the busier agent)."""
    enc = model.encoding
    nA = enc.n_agents
    seg = _segments(enc, genes)
    F = model.compiled.num_facts
    main = _main_positions(model, genes, seg)
    L = len(genes)
    rows, donors = [], []

    def can(j: int, y: int) -> bool:
        return enc.bind[int(genes[j]) - nA - 1, y] >= 0

    deps = {j: _dependents(model, genes, seg, j) for j in main}
    news = {j: _new_facts(model, int(enc.bind[int(genes[j]) - nA - 1, seg[j]])) for j in main}
    given = []

    def moved(pairs: list[tuple[int, int]]) -> np.ndarray:
        keep = np.ones(L, dtype=bool)
        tail = []
        for j, y in pairs:
            take = [j] + [k for k in deps[j] if keep[k] and can(k, y)]
            keep[take] = False
            tail += [y + 1] + [int(genes[k]) for k in take]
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
            for y1 in range(nA):
                for y2 in range(nA):
                    if y1 != y2 and c not in (y1, y2) and can(j, y1) and can(k, y2):
                        rows.append(moved([(j, y1), (k, y2)]))
                        donors.append((c, -1))
    if not rows:
        return (np.zeros((0, L + 4), dtype=np.int32), np.zeros((0, 2), dtype=np.int32),
                np.zeros((0, F), dtype=bool))
    w = max(len(r) for r in rows)
    out = np.zeros((len(rows), w), dtype=np.int32)
    for i, r in enumerate(rows):
        out[i, :len(r)] = r
    return out, np.asarray(donors, dtype=np.int32), _fact_mask(given, F)


def _repair_setup(model: FitnessModel, pop: np.ndarray, room: int):
    """The achiever tables, and ``pop`` with ``room`` inactive genes more."""
    ach = mutation.build_achievers(model.compiled, model.task.goal)
    return ach, np.ascontiguousarray(np.pad(pop, ((0, 0), (0, room))), dtype=np.int32)


def _settle(model: FitnessModel, pop: np.ndarray, donor: np.ndarray, given: np.ndarray,
            rounds: int, room: int, rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """Repair :func:`transferred` and :func:`paired` rows: a donor's step
    that fails for want of a fact in ``given`` (bool[M, F]: what only the
    moved tasks made) is dropped (it needed the task given away: cascade);
    any other failure, such as the moved task waiting for its new agent to
    get there, and any missing goal atom get an achiever inserted
    (load-balanced, see :func:`planner.ga.mutation.mut_insert_achiever`),
    ``rounds`` times.  ``donor`` is int32[M] (one donor a row) or int32[M, k]
    (several, -1 padded).  (A trade's agents are donors and receivers at
    once: cascading on the agent alone dropped the task each received.)"""
    donor = np.asarray(donor, dtype=np.int32)
    donor = donor[:, None] if donor.ndim == 1 else donor
    ach, pop = _repair_setup(model, pop, room)
    evals = 0
    for _ in range(rounds):
        f = evaluate(model, pop)
        evals += len(pop)
        if bool(f.feasible.all()):
            break
        dropped = mutation.mut_drop_failing(pop, rng=rng, enc=model.encoding, rate=1.0,
                                            fail=f.fail)
        grown = mutation.mut_insert_achiever(pop, rng=rng, enc=model.encoding, rate=1.0,
                                             fail=f.fail, final_facts=f.final_facts,
                                             achievers=ach, fail_facts=f.fail_facts,
                                             compiled=model.compiled, explore=0.0,
                                             balance=1.0)
        fact = np.maximum(f.fail[:, 2], 0)
        cascade = ((f.fail[:, 0] >= 0) & (f.fail[:, 1] == kernel.F_MISSING)
                   & given[np.arange(len(pop)), fact] & (f.fail[:, 3:4] == donor).any(axis=1))
        pop = np.where(f.feasible[:, None], pop, np.where(cascade[:, None], dropped, grown))
        pop = np.ascontiguousarray(pop, dtype=np.int32)
    return pop, evals


def _repair(model: FitnessModel, pop: np.ndarray, rounds: int, room: int,
            rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """``rounds`` of achiever insertion (the informed growth of
    :mod:`planner.ga.mutation`, no exploration) on every row."""
    ach, pop = _repair_setup(model, pop, room)
    evals = 0
    for _ in range(rounds):
        f = evaluate(model, pop)
        evals += len(pop)
        pop = mutation.mut_insert_achiever(pop, rng=rng, enc=model.encoding, rate=1.0,
                                           fail=f.fail, final_facts=f.final_facts,
                                           achievers=ach, fail_facts=f.fail_facts,
                                           compiled=model.compiled, explore=0.0,
                                           balance=model.config.balance_rate)
    return np.ascontiguousarray(pop, dtype=np.int32), evals


def polish(model: FitnessModel, chromosome: np.ndarray, *, max_rounds: int = 100,
           batch: int = 4096, kicks: int = 3, width: int = 3,
           transfer: bool = True, pairs: bool = False, far: bool = False,
           rng: np.random.Generator | None = None) -> tuple[np.ndarray, Fitness, int]:
    """Hill-climb ``chromosome`` (int32[L]) by :func:`neighbours`, then up to
    ``kicks`` times hand a block of tasks to another agent
    (:func:`reassigned`), repair the ``width`` cheapest feasible results and
    climb from them, keeping any that ends cheaper.  With ``transfer``, the
    kick candidates also include every main task given to another agent
    (:func:`transferred`, repaired by :func:`_settle`): the move that
    re-balances a plan in which one agent tours every site while others
    idle.

    Returns the improved chromosome (active genes only), its fitness (one
    row) and the number of individuals evaluated.  A chromosome that is not
    feasible is returned as it is (compacted): polishing is for plans.
    ``rng`` breaks the repairs' ties (the GA passes its own generator; None:
    a fixed seed, so that a direct call is repeatable).
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    x = np.asarray(chromosome, dtype=np.int32)
    x = np.ascontiguousarray(x[x > 0])
    fx = evaluate(model, x[None, :])
    evals = 1
    if not bool(fx.feasible[0]) or len(x) == 0:
        return x, fx, evals
    memo: dict = {}
    x, fx, n = _climb(model, x, fx, max_rounds, batch, memo=memo)
    evals += n
    for _ in range(kicks):
        cand = reassigned(model, x)
        if len(cand):
            cand, n = _repair(model, cand, 4, 8, rng)
            evals += n
        extra = []
        if transfer:
            moved, donor, given = transferred(model, x)
            if len(moved):
                moved, n = _settle(model, moved, donor, given, 10, 10, rng)
                evals += n
                if far:
                    # two groups: work taken off a critical agent (only
                    # that cuts the makespan), and the rest (it lowers the
                    # other agents' finish times, which the cost counts too,
                    # and frees an agent for the next move off the critical
                    # one: the chains of re-assignments a local optimum needs)
                    crit = critical_agents(model, x)
                    focus = np.isin(donor, crit)
                    extra += [moved[m] for m in (focus, ~focus) if m.any()]
                else:
                    w = max(cand.shape[1], moved.shape[1]) if len(cand) else moved.shape[1]
                    cand = np.concatenate([np.pad(c, ((0, 0), (0, w - c.shape[1])))
                                           for c in (cand, moved) if len(c)])
        groups = ([cand] if len(cand) else []) + extra
        if pairs:
            two, donor, given = paired(model, x, critical_agents(model, x))
            if len(two):
                two, n = _settle(model, two, donor, given, 10, 10, rng)
                evals += n
                groups.append(two)
        if not groups:
            break
        improved = False
        for gi, cand in enumerate(groups):
            # each group climbs from its own `width` cheapest feasible rows
            cand = np.ascontiguousarray(cand, dtype=np.int32)
            f = evaluate(model, cand)
            evals += len(cand)
            ok = np.nonzero(f.feasible)[0]
            ok = ok[np.argsort(f.cost[ok], kind="stable")]
            if far:
                # one start per assignment of the main tasks, and none with
                # x's: most repaired rows are x again, or x with a status
                # step moved, and would fill the width
                seen = set(assignments(model, x[None, :]))
                keys = assignments(model, cand)
                keep = []
                for i in ok.tolist():
                    key = keys[i]
                    if key not in seen:
                        seen.add(key)
                        keep.append(i)
                ok = np.asarray(keep, dtype=np.int64)[:2 * width]
                # rank the starts by their cost once cleaned up (repaired
                # transfers carry detours that hide the good ones)
                clean = []
                for i in ok.tolist():
                    y = np.ascontiguousarray(cand[i][cand[i] > 0])
                    y, fy, n = _climb(model, y, evaluate(model, y[None, :]), max_rounds, batch,
                                      True, True, memo)
                    evals += n + 1
                    clean.append(float(fy.cost[0]))
                    cand[i] = 0
                    cand[i, :len(y)] = y
                ok = ok[np.argsort(clean, kind="stable")]
            for i in ok[:width].tolist():
                y = np.ascontiguousarray(cand[i][cand[i] > 0])
                # far cuts only after transfers (the costly neighbourhood)
                y, fy, n = _climb(model, y, evaluate(model, y[None, :]), max_rounds, batch,
                                  far and gi > 0, memo=memo)
                evals += n + 1
                if float(fy.cost[0]) < float(fx.cost[0]) - 1e-9:
                    x, fx, improved = y, fy, True
        if not improved:
            break
    return x, fx, evals
