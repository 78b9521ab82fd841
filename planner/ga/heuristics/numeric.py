"""How far a numeric condition is from holding, and what it takes to make it hold.

A numeric condition is a linear form compared with 0, ``sum coef * value +
const op 0``.  Its *gap* is how far the form must move (0 once it holds);
a step's *contribution* is how far it moves the form the right way, read
at the values where it would apply.  The number of times a step must be
repeated to close the gap is ``ceil(gap / contribution)``, and the cost of
the condition is, as in ENHSP's numeric h^add (Scala, Haslum, Thiebaux and
Ramirez, "Subgoaling techniques for satisficing and optimal numeric
planning", JAIR 2020), the least over the steps that move it of their
facts' h_add cost, once, plus their own cost times the repetitions: a
quantity of 38 bought in lots of 17, 9 and 4 asks for several purchases,
and a counter raised by one asks for as many increments as it is short.
The contribution is taken at the current values (exact for the simple
effects ``increase x c`` ENHSP's formula assumes; for an effect whose size
depends on the state, such as a purchase of what a market has on sale,
the estimate of the next step, recomputed after it).

:func:`rank_movers` ranks a construction's candidate steps by that cost;
:func:`goal_order` orders numeric goal conditions so that the steps that
make one true do not undo one made true before (a chain of counters, each
one above the one before, is raised from the bottom).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.ga.sim import rules
from planner.ga.sim.rules import _cmp, _lin

if TYPE_CHECKING:
    from planner.ga.heuristics.construct import Constructor

#: a strict comparison's gap past the bound: the kernel's tolerance, twice
STRICT = 2 * rules.TOL

#: a numeric condition ``(idx, coef, const, op)``: fluents (-1 padded),
#: coefficients, constant and comparator (:data:`planner.ga.sim.rules.OP_GE` ...)
Condition = tuple[np.ndarray, np.ndarray, float, int]


def gap(v: float, op: int) -> float:
    """How far the form's value ``v`` must move for ``v op 0`` to hold (0 if it holds)."""
    if _cmp(v, op):
        return 0.0
    if op == rules.OP_GE:
        return -v
    if op == rules.OP_GT:
        return -v + STRICT
    if op == rules.OP_LE:
        return v
    if op == rules.OP_LT:
        return v + STRICT
    return abs(v)


def direction(v: float, op: int) -> float:
    """+1 if the form must grow for ``v op 0`` to hold, -1 if it must fall."""
    if op in (rules.OP_GE, rules.OP_GT):
        return 1.0
    if op in (rules.OP_LE, rules.OP_LT):
        return -1.0
    return -1.0 if v > 0 else 1.0


def repetitions(g: float, contribution: float) -> int:
    """How many times a step that moves the form by ``contribution`` (> 0)
    must be taken to close a gap of ``g``."""
    return int(repetitions_all(g, contribution))


def repetitions_all(g, contribution):
    """:func:`repetitions` of arrays of gaps or contributions at once (as
    floats)."""
    return np.maximum(1.0, np.ceil(np.divide(g, contribution) - 1e-9))


def hurts(change: float, v: float, op: int) -> bool:
    """Whether moving the form by ``change`` (from ``v``) goes the wrong way
    for ``v op 0``: down for ``>=``, up for ``<=``, away from 0 for ``=``."""
    if change == 0.0:
        return False
    if op in (rules.OP_GE, rules.OP_GT):
        return change < 0
    if op in (rules.OP_LE, rules.OP_LT):
        return change > 0
    return abs(v + change) > abs(v)


def condition(c, slot: tuple) -> Condition:
    """The numeric condition at ``slot`` of the compiled arrays: ``("g", k)``
    the first goal alternative's k-th, ``(a, s, k)`` action a's k-th of slot s."""
    if slot[0] == "g":
        k = slot[1]
        return (c.goal_nidx[0, k], c.goal_ncoef[0, k], float(c.goal_nconst[0, k]),
                int(c.goal_nop[0, k]))
    a, s, k = slot
    return (c.ncond_idx[a, s, k], c.ncond_coef[a, s, k], float(c.ncond_const[a, s, k]),
            int(c.ncond_op[a, s, k]))


def holds(cond: Condition, values: np.ndarray) -> bool:
    return bool(_cmp(_lin(cond[0], cond[1], cond[2], values), cond[3]))


def movers(con: Constructor, idx: np.ndarray) -> np.ndarray:
    """The steps with a numeric effect on one of the fluents ``idx``."""
    parts = [con.movers.get(int(j), np.zeros(0, np.int64)) for j in idx.tolist() if j >= 0]
    if not parts:
        return np.zeros(0, np.int64)
    return np.unique(np.concatenate(parts)).astype(np.int64)


def reached(con: Constructor, b: int, values: np.ndarray) -> np.ndarray | None:
    """``values`` with each fluent of step ``b``'s false one-fluent numeric
    start conditions moved one unit past its bound (``(> (loaded ?g ?t) 0)``:
    1), None if every such condition holds (or none has one fluent).  Why:
    a step whose effect's size is the very quantity its condition asks to
    be there (unload what is loaded: ``(increase (stored ?g) (loaded ?g
    ?t))``) moves nothing at the values before it applies, yet does once its
    conditions are reached; read there, it is a mover."""
    c = con.c
    out = None
    for k in range(int(c.ncond_n[b, 0])):
        idx, coef, const, op = condition(c, (b, 0, k))
        m = idx >= 0
        if m.sum() != 1 or coef[m][0] == 0.0 or (idx >= len(values) - 1).any():
            continue
        vs = values if out is None else out
        v = _lin(idx, coef, const, vs)
        if _cmp(v, op) or v != v:
            continue
        j, a = int(idx[m][0]), float(coef[m][0])
        out = vs.copy() if out is None else out
        # a * x + const = want: the bound, then one unit further its way
        target = -const + direction(v, op) * (1.0 if op != rules.OP_EQ else 0.0)
        out[j] = target / a
    return out


def contribution(con: Constructor, b: int, idx: np.ndarray, coef: np.ndarray,
                 values: np.ndarray, want: float) -> tuple[float, bool]:
    """How far step ``b`` moves ``sum coef * value`` the way ``want`` (+1,
    -1) asks, and whether that is its size at ``values`` (True) or at the
    values its own numeric conditions reach (:func:`reached`, False: the
    size is not known before them, one step is counted)."""
    ch = want * con.change(b, idx, coef, values)
    if ch > 0:
        return ch, True
    vs = reached(con, b, values)
    if vs is None:
        return ch, True
    return want * con.change(b, idx, coef, vs), False


def _fact_cost(con: Constructor, b: int, state: np.ndarray, h: np.ndarray) -> float:
    pre = con.pre_list[b]
    return float(h[pre[~state[pre]]].sum())


def _numeric_pre_cost(con: Constructor, b: int, state: np.ndarray, values: np.ndarray,
                      h: np.ndarray) -> float:
    """The cost of step ``b``'s false numeric start conditions, one level
    deep (their movers' facts and repetitions; the movers' own numeric
    conditions counted as free, as h^add's one-level recursion)."""
    c = con.c
    n = int(c.ncond_n[b, 0])
    if not n:
        return 0.0
    vs = values.copy()
    con._set_duration(b, vs)
    total = 0.0
    for k in range(n):
        idx, coef, const, op = condition(c, (b, 0, k))
        if (idx >= len(values) - 1).any():
            continue     # reads ?duration: the step's own
        v = _lin(idx, coef, const, vs)
        g = gap(v, op)
        if g <= 0.0:
            continue
        want = direction(v, op)
        best = np.inf
        for d in movers(con, idx).tolist():
            ch, exact = contribution(con, d, idx[idx >= 0], coef[idx >= 0], values, want)
            if ch > 0:
                best = min(best, _fact_cost(con, d, state, h)
                           + (repetitions(g, ch) if exact else 1) * float(con.cost[d]))
        total += best
    return total


def rank_movers(con: Constructor, state: np.ndarray, values: np.ndarray, h: np.ndarray,
                cond: Condition, jitter: np.ndarray | None = None
                ) -> list[tuple[float, int, int]]:
    """(estimate, step, repetitions) of every step that moves ``cond`` the
    right way at ``values``, cheapest first: its false facts' h_add cost
    once, its false numeric conditions' cost, and its own cost times the
    repetitions that close the gap (times ``jitter[step]``, the
    construction's noise)."""
    idx, coef, const, op = cond
    m = idx >= 0
    idx, coef = idx[m], coef[m]
    v = _lin(idx, coef, const, values)
    g = gap(v, op)
    if g <= 0.0 or v != v:
        return []
    want = direction(v, op)
    out = []
    for b in movers(con, idx).tolist():
        ch, exact = contribution(con, b, idx, coef, values, want)
        if not ch > 0:
            continue
        k = repetitions(g, ch) if exact else 1
        est = (_fact_cost(con, b, state, h) + _numeric_pre_cost(con, b, state, values, h)
               + k * float(con.cost[b]))
        if jitter is not None:
            est *= float(jitter[b])
        if np.isfinite(est):
            out.append((est, b, k))
    out.sort()
    return out


def goal_order(con: Constructor, state: np.ndarray, values: np.ndarray, h: np.ndarray,
               conds: list[Condition]) -> list[int]:
    """The order to make ``conds`` true in: condition i before j when the
    step that would make i true (the cheapest of :func:`rank_movers`) moves
    j the wrong way, so that j, made true after, is not undone (ties in
    the goal's order; a cycle broken at the condition with the fewest
    conditions left to come before it)."""
    n = len(conds)
    before: list[set[int]] = [set() for _ in range(n)]
    for i, ci in enumerate(conds):
        ranked = rank_movers(con, state, values, h, ci)
        if not ranked:
            continue
        b = ranked[0][1]
        for j, (idx, coef, const, op) in enumerate(conds):
            if j == i:
                continue
            m = idx >= 0
            ch = con.change(b, idx[m], coef[m], values)
            if hurts(ch, _lin(idx, coef, const, values), op):
                before[j].add(i)
    order: list[int] = []
    left = set(range(n))
    while left:
        free = [j for j in left if not (before[j] & left)]
        j = min(free) if free else min(left, key=lambda j: (len(before[j] & left), j))
        order.append(j)
        left.discard(j)
    return order


def _lin_all(idx: np.ndarray, coef: np.ndarray, const: np.ndarray,
             values: np.ndarray) -> np.ndarray:
    """:func:`~planner.ga.sim.rules._lin` of every form at once: ``idx``,
    ``coef`` [..., k] (-1 padded), ``const`` [...]; ``values`` ends with
    the NaN slot a -1 (and ``?duration``) reads."""
    x = np.where(idx >= 0, values[np.where(idx >= 0, idx, len(values) - 1)], 0.0)
    return const + (np.where(idx >= 0, coef, 0.0) * x).sum(axis=-1)


def directions(compiled, memo: dict) -> np.ndarray:
    """bool[N, 2]: whether some step's numeric effect can raise (column 0)
    or lower (column 1) each fluent, its size read at the initial values
    (an assignment or a scaling either way; one of undefined size
    neither).  Kept in ``memo``."""
    got = memo.get("directions")
    if got is not None:
        return got
    c = compiled
    N = len(c.init_values)
    values = np.append(np.asarray(c.init_values, dtype=np.float64), np.nan)
    fl = np.asarray(c.neff_fluent)
    on = np.arange(fl.shape[-1]) < np.asarray(c.neff_n)[..., None]
    r = _lin_all(np.asarray(c.neff_idx), np.asarray(c.neff_coef), np.asarray(c.neff_const),
                 values)
    op = np.asarray(c.neff_op)
    sign = np.where(op == rules.EFF_INCREASE, np.sign(r),
                    np.where(op == rules.EFF_DECREASE, -np.sign(r), np.nan))
    on &= r == r          # an undefined size (a static the problem leaves out)
    out = np.zeros((N, 2), dtype=bool)
    either = on & (sign != sign)      # assign, scale: either way
    out[fl[on & ((sign > 0) | either)], 0] = True
    out[fl[on & ((sign < 0) | either)], 1] = True
    memo["directions"] = out
    return out


def movable(compiled, memo: dict, which: tuple) -> bool:
    """Whether some step can move one of the numeric conditions ``which``
    names (``("g",)`` the goal's, ``("a", a)`` step a's start ones,
    ``("task",)`` any of them) the way it must go from the initial values
    (:func:`directions`): where none can (fuel only spent), the
    repetition replays no row for them, and for a task where none can,
    it draws no number and the constructor does not produce.  Kept in
    ``memo``."""
    if which in memo:
        return memo[which]
    c = compiled
    ups = directions(c, memo)
    N = len(c.init_values)
    values = np.append(np.asarray(c.init_values, dtype=np.float64), np.nan)
    parts = []
    if which[0] in ("g", "task"):
        n = int(c.goal_nn[0])
        parts.append((c.goal_nidx[0, :n], c.goal_ncoef[0, :n], c.goal_nconst[0, :n],
                      c.goal_nop[0, :n]))
    if which[0] == "a":
        a, n = which[1], int(c.ncond_n[which[1], 0])
        parts.append((c.ncond_idx[a, 0, :n], c.ncond_coef[a, 0, :n], c.ncond_const[a, 0, :n],
                      c.ncond_op[a, 0, :n]))
    if which[0] == "task":
        on = np.arange(c.ncond_op.shape[-1]) < np.asarray(c.ncond_n)[:, 0, None]
        parts.append((c.ncond_idx[:, 0][on], c.ncond_coef[:, 0][on], c.ncond_const[:, 0][on],
                      c.ncond_op[:, 0][on]))
    ok = False
    for idx, coef, const, op in parts:
        idx, coef = np.asarray(idx), np.asarray(coef)
        if idx.size == 0:
            continue
        v = _lin_all(idx, coef, np.asarray(const, dtype=np.float64), values)
        op = np.asarray(op)
        want = np.where((op == rules.OP_GE) | (op == rules.OP_GT), 1.0,
                        np.where((op == rules.OP_LE) | (op == rules.OP_LT), -1.0,
                                 np.where(v > 0, -1.0, 1.0)))
        real = (idx >= 0) & (idx < N) & (v == v)[..., None]   # undefined: holds nowhere
        up = want[..., None] * coef > 0
        j = np.where(real, idx, 0)
        if (real & ((ups[j, 0] & up) | (ups[j, 1] & ~up))).any():
            ok = True
            break
    memo[which] = bool(ok)
    return bool(ok)


class NumericRelaxation:
    """The first plan's search estimate with numeric conditions: FF's relaxed
    plan (:meth:`Constructor.h_ff`), where a step whose numeric start
    conditions fail needs their movers first, and where the plan spends
    more of a quantity than the state has, its refills are counted.

    Three parts, after ENHSP's subgoaling (Scala et al., JAIR 2020) and the
    resource checks of Metric-FF's successors:

    1. *Reachability without the numbers that fail*: h_add with the steps
       whose numeric start conditions fail left out, so a rover stranded
       short of energy away from the sun reaches no waypoint (a dead end).
    2. *Subgoaling*: each failing condition costs its cheapest mover's
       h_add (from part 1) plus its own cost times the repetitions that
       close the gap (:func:`repetitions`); the steps' costs are raised by
       it, h_add is run again, and the relaxed plan takes the movers (the
       recharges before the drive) and their conditions' facts.
    3. *Budget*: the relaxed plan ignores what its steps spend; for each
       condition its steps need, the spending of the plan's steps past the
       state's slack (the last spender's own spending excepted: a condition
       is checked before the step spends) asks for that many refills of the
       cheapest mover, counted with their conditions' facts.  A rover that
       must drive five roads on the energy of two is told to recharge first,
       while it stands in the sun.

    Without any numeric start condition, or where no step moves one the way
    it must go (:func:`movable`: a fuel only spent), the estimate is the
    relaxed plan's length, as :meth:`Constructor.h_ff` gives it: on
    satellite-numeric the left-out slews of a satellite short of fuel
    changed the metric of 3 of the 9 instances solved at 10 s, 2 of them
    for the worse, and no coverage.
    """

    def __init__(self, con: Constructor) -> None:
        c = con.c
        self.con = con
        self.A = con.A
        n0 = np.asarray(c.ncond_n)[:, 0].astype(np.int64)
        K = int(n0.max(initial=0))
        # where no step moves a condition the way it must go (satellites'
        # fuel only spent), there is nothing to subgoal on or refill
        self.active = K > 0 and movable(c, {}, ("task",))
        if not self.active:
            return
        self.idx = np.asarray(c.ncond_idx)[:, 0, :K]
        self.coef = np.asarray(c.ncond_coef)[:, 0, :K]
        self.const = np.asarray(c.ncond_const, dtype=np.float64)[:, 0, :K]
        self.op = np.asarray(c.ncond_op)[:, 0, :K]
        N = len(c.init_values)
        on = np.arange(K)[None, :] < n0[:, None]
        # a condition on ?duration is the step's own: taken as holding
        on &= ~(self.idx >= N).any(axis=2)
        self.on = on
        # one id per distinct condition (the same for every drive of a rover)
        rows = np.concatenate([self.idx.reshape(self.A * K, -1).astype(np.float64),
                               self.coef.reshape(self.A * K, -1),
                               self.const.reshape(-1, 1), self.op.reshape(-1, 1)], axis=1)
        _u, inv = np.unique(rows, axis=0, return_inverse=True)
        self.form = inv.reshape(self.A, K)
        self.first: dict[int, tuple[int, int]] = {}
        for a, k in zip(*np.nonzero(on)):
            self.first.setdefault(int(self.form[a, k]), (int(a), int(k)))
        eff_n = np.asarray(c.neff_n)                         # [A, S]
        ops = np.asarray(c.neff_op)                          # [A, S, K]
        live = np.arange(ops.shape[-1]) < eff_n[..., None]
        written = np.zeros(N + 1, dtype=bool)
        written[np.asarray(c.neff_fluent)[live]] = True
        written[N:] = True                                   # ?duration: the step's own
        ridx = np.asarray(c.neff_idx)
        # an effect that adds a constant or a fluent no step writes (a
        # crate's weight) changes a form by the same amount in every state
        fixed = (((ops == rules.EFF_INCREASE) | (ops == rules.EFF_DECREASE))
                 & ((ridx < 0) | ~written[np.clip(ridx, 0, N)]).all(axis=-1))
        self.constant = (fixed | ~live).reshape(self.A, -1).all(axis=1)
        self._changes: dict[int, np.ndarray] = {}
        self._movers: dict[int, np.ndarray] = {}

    def _cond(self, f: int) -> Condition:
        a, k = self.first[f]
        m = self.idx[a, k] >= 0
        return self.idx[a, k][m], self.coef[a, k][m], float(self.const[a, k]), int(self.op[a, k])

    def changes(self, f: int, steps: np.ndarray, values: np.ndarray) -> np.ndarray:
        """The steps' changes of condition ``f``'s form at ``values`` (those
        of :attr:`constant` steps computed once, 0 for a step that is no
        mover)."""
        table = self._changes.get(f)
        idx, coef, _k, _op = self._cond(f)
        if table is None:
            table = self._changes[f] = np.zeros(self.A)
            ds = self.movers(f)
            table[ds] = np.nan
            for d in ds[self.constant[ds]].tolist():
                table[d] = self.con.change(d, idx, coef, values)
        out = table[steps]
        miss = np.isnan(out)
        if miss.any():
            out[miss] = [self.con.change(int(b), idx, coef, values) for b in steps[miss]]
        return out

    def movers(self, f: int) -> np.ndarray:
        got = self._movers.get(f)
        if got is None:
            got = self._movers[f] = movers(self.con, self._cond(f)[0])
        return got

    def _best_mover(self, f: int, g: float, want: float, values: np.ndarray,
                    ha: np.ndarray, cost: np.ndarray) -> tuple[float, int, int]:
        """(estimate, mover, repetitions) of the cheapest mover of ``f`` that
        closes a gap ``g`` (``ha``: the movers' h_add), (inf, -1, 0) if none."""
        ds = self.movers(f)
        ch = want * self.changes(f, ds, values)
        use = (ch > 0) & np.isfinite(ha[ds])
        if not use.any():
            return np.inf, -1, 0
        ds, ch = ds[use], ch[use]
        k = repetitions_all(g, ch)
        est = ha[ds] + (k - 1) * cost[ds]
        i = int(np.argmin(est))                           # the first cheapest
        return float(est[i]), int(ds[i]), int(k[i])

    def estimate(self, state: np.ndarray, values: np.ndarray,
                 goal: np.ndarray) -> tuple[float, list[int]]:
        """(estimate, the relaxed plan's actions with the movers) from
        (``state``, ``values``) to the goal atoms ``goal``; inf at a dead end."""
        con = self.con
        if not self.active:
            h, acts = con.h_ff(state, goal)
            return (float(len(set(acts))) if np.isfinite(h) else np.inf), acts
        vals = values.copy()
        vals[-1] = 0.0
        form_v = _lin_all(self.idx, self.coef, self.const, vals)
        ok = _holds_all(form_v, self.op)
        failing = self.on & ~ok
        bad = failing.any(axis=1)
        cost = con.cost
        pen = np.zeros(self.A)
        extra = 0.0
        fixes: dict[int, tuple[float, int, int]] = {}
        if bad.any():
            cost0 = cost.copy()
            cost0[bad] = np.inf
            _h0, ha0 = con._h_add_all(state, cost0)
            rows, ks = np.nonzero(failing)
            fs = self.form[rows, ks]
            for f, i in zip(*np.unique(fs, return_index=True)):
                v = float(form_v[rows[i], ks[i]])
                op = int(self.op[rows[i], ks[i]])
                fixes[int(f)] = self._best_mover(int(f), gap(v, op), direction(v, op),
                                                 values, ha0, cost)
            np.add.at(pen, rows, [fixes[int(f)][0] for f in fs.tolist()])
        h, ha = con._h_add_all(state, cost + pen)
        if not np.isfinite(h[goal]).all():
            return np.inf, []
        plan = con.relaxed_plan(state, ha)
        acts = plan.run([int(g) for g in goal])
        if acts is None:
            return np.inf, []
        # the movers of the failing conditions the plan's steps have
        done_forms: set[int] = set()
        for a in list(dict.fromkeys(acts)):
            if not bad[a]:
                continue
            for k in np.nonzero(failing[a])[0].tolist():
                f = int(self.form[a, k])
                if f in done_forms:
                    continue
                done_forms.add(f)
                _e, d, reps = fixes[f]
                acts.append(d)
                extra += reps - 1
                if plan.run(con.pre_list[d].tolist()) is None:
                    return np.inf, []
        # the budget: what the plan's steps spend of each condition they need
        uniq = list(dict.fromkeys(acts))
        uniq_arr = np.asarray(uniq, dtype=np.int64)
        need: dict[int, float] = {}
        for a in uniq:
            for k in np.nonzero(self.on[a] & ok[a])[0].tolist():
                f = int(self.form[a, k])
                if f in need or f in done_forms:
                    continue
                v = float(form_v[a, k])
                op = int(self.op[a, k])
                want = direction(v, op)
                spent = -want * self.changes(f, uniq_arr, values)
                spent = spent[spent > 0]
                if not len(spent):
                    continue
                slack = abs(v) if op != rules.OP_EQ else 0.0
                short = float(spent.sum() - spent.max()) - slack
                if short > rules.TOL:
                    need[f] = short
        # one refill serves every condition on its quantity (energy >= 8 for
        # a drive, >= 3 for a sample): a mover's most repetitions count
        refills: dict[int, int] = {}
        for f, short in need.items():
            a, k = self.first[f]
            v = float(form_v[a, k])
            op = int(self.op[a, k])
            _e, d, reps = self._best_mover(f, short, direction(v, op), values, ha, cost)
            if d >= 0:       # else nothing refills it: the search finds out
                refills[d] = max(refills.get(d, 0), reps)
        for d, reps in refills.items():
            # a mover the plan has already counts once
            extra += reps if d in uniq else reps - 1
            acts.append(d)
            if plan.run(con.pre_list[d].tolist()) is None:
                return np.inf, []
        return float(len(set(acts))) + extra, acts


def _holds_all(v: np.ndarray, op: np.ndarray) -> np.ndarray:
    """:func:`~planner.ga.sim.rules._cmp` of every form at once (NaN: false)."""
    t = rules.TOL
    with np.errstate(invalid="ignore"):
        return np.select([op == rules.OP_GE, op == rules.OP_GT, op == rules.OP_LE,
                          op == rules.OP_LT], [v >= -t, v > t, v <= t, v < -t],
                         np.abs(v) <= t) & (v == v)

