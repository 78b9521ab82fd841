"""One construction: means-ends analysis on the simulated state.

:class:`Run` holds a construction's state (the facts and fluents reached,
the steps so far, each agent's plan duration, the h_add estimates) and its
recursion: :meth:`Run.achieve` makes a fact true by the achiever of least
estimate, its false conditions first (the costliest first), taking a failed
branch's steps back; :meth:`Run.falsify` makes a fact a step forbids false;
:meth:`Run.make_numeric` repeats a producer until a numeric condition
holds; :meth:`Run.achieve_protected` achieves a goal atom such that the
ones made false so far stay reachable.  The tables and the simulation it
reads are the :class:`~planner.ga.heuristics.construct.Constructor`'s (a
durative task's: the snap walk of :mod:`planner.ga.heuristics.walk`, kept
in :attr:`Run.walk`, :meth:`Run.applies` and :meth:`Run.take`); the
method is the module docstring of :mod:`planner.ga.heuristics.construct`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.ga.heuristics import numeric
from planner.ga.heuristics import walk as snap
from planner.ga.sim import rules
from planner.ga.sim.rules import _cmp, _lin

if TYPE_CHECKING:
    from planner.ga.heuristics.construct import Constructor


class Run:
    """One construction: the simulated state, the steps so far, each agent's
    plan duration, and the h_add estimates (recomputed lazily when a step
    made a fact false that they counted as free)."""

    def __init__(self, con: Constructor, rng: np.random.Generator, noise: float) -> None:
        self.con = con
        self.state = con.init.copy()
        self.values = con.init_values.copy()
        self.ready = np.zeros(max(con.enc.n_agents, 1))
        self.steps: list[int] = []
        self.stack: set[int] = set()
        # facts reached for the steps under way, kept by the achievers chosen
        # for their other conditions (:meth:`choose`): fact -> how many hold it
        self.guard: dict[int, int] = {}
        self.jitter = 1.0 + noise * rng.random(con.A)
        self.h = self.ha = None
        self.changed = True
        # a bound on the work: failed branches are taken back, so the step
        # limit alone does not bound the recursion
        self.calls = 0
        self.banned: set[int] = set()   # goal achievers that failed achieve_protected
        # goal atoms made false, to be made true again: the agent that did it
        # in the last check (-1: none or unknown)
        self.owed: dict[int, int] = {}
        self.budget = 40 * len(con.goal) + 400
        # numeric conditions made true by repeated producers: only once the
        # achievers that need none have failed (a battery's vehicle is
        # changed before it is recharged)
        self.produce = False
        # numeric conditions that must stay true while another is made true
        # (numeric_goals: the goal's, made true before)
        self.protect: list = []
        # a durative task's snap walk (heuristics/walk.py): ``state`` is then
        # what the reasoning sees (the facts that hold now or that a pending
        # end adds), ``values`` the fluents now; the walk is never changed in
        # place, so a branch is taken back by keeping the old one
        self.walk = snap.new_walk(con.snap, con.eps, con.parts) if con.snap is not None else None
        self._placed: tuple | None = None
        if self.walk is not None:
            self._sync()

    def _sync(self) -> None:
        self.state = snap.seen(self.walk)
        self.values = snap.values(self.walk)

    def applies(self, a: int) -> bool:
        """Whether step ``a`` applies now: in the compressed step's
        simulation, or for a durative task where the kernel's snap walk
        would start it without a fault (the placement is kept for
        :meth:`take`)."""
        if self.walk is None:
            return self.con.applicable(a, self.state, self.values)
        nxt = snap.place(self.walk, a, int(self.con.agent[a]), len(self.steps))
        self._placed = (a, self.walk, nxt)
        return nxt is not None

    def take(self, a: int) -> None:
        """Apply step ``a``, which :meth:`applies` (the caller appends it)."""
        if self.walk is None:
            self.con.apply(a, self.state, self.values)
            return
        p = self._placed
        nxt = p[2] if p is not None and p[0] == a and p[1] is self.walk else \
            snap.place(self.walk, a, int(self.con.agent[a]), len(self.steps))
        self.walk = nxt
        self._placed = None
        self._sync()

    def refresh(self, force: bool = False) -> None:
        if self.changed or force:
            self.h, ha = self.con.h_add(self.state)
            self.ha = ha * self.jitter
            self.changed = False

    def choose(self, f: int, agent: int, top: bool, skip: set[int],
               cand: np.ndarray | None = None) -> int:
        """The achiever of ``f`` to use: of the least estimate from the state
        now (plus the agent's plan duration so far for a goal atom, i.e. the
        agent that would finish it first; for a precondition, the consumer's
        own agent's achievers when it has any); of ``cand`` when given (the
        deleters of a fact to make false)."""
        con = self.con
        deleters = cand
        cand = con.adders(f) if cand is None else cand
        skip = skip | self.banned if top and self.banned else skip
        if skip:
            cand = cand[~np.isin(cand, list(skip))]
        if len(cand) == 0:
            return -1
        if self.guard:
            # the conditions already reached for the step this one serves
            # stay reached where another achiever can do it (means-ends
            # analysis's protection: the crate lifted to clear the one below
            # is not put back on it to free the hoist)
            keep = ~np.isin(con.net_del[cand], list(self.guard)).any(axis=1)
            if keep.any():
                cand = cand[keep]
        pre = con.pre[cand]
        false_now = ~np.append(self.state, True)[pre]
        if self.changed and (false_now & (self.h[pre] == 0)).any():
            self.refresh()      # a step made a fact false that the estimates counted free
        if deleters is None and np.isfinite(self.h[f]):
            # an achiever that needs a fact at least as costly as ``f``
            # itself goes round in a circle (the crate lifted at the depot
            # must first be at the depot: dropped there by the hoist that
            # would lift it); tried after the others (h_add's best achiever
            # never is one: its conditions cost less than it)
            ahead = ~(false_now & (self.h[pre] >= self.h[f])).any(axis=1)
            if ahead.any() and not ahead.all():
                cand, pre, false_now = cand[ahead], pre[ahead], false_now[ahead]
        est = np.where(false_now, self.h[pre], 0.0).sum(axis=1) + con.cost[cand]
        est = est * self.jitter[cand]
        ok = np.isfinite(est)
        if not ok.any():
            return -1
        cand, est = cand[ok], est[ok]
        ag = con.agent[cand]
        wait = np.where(ag >= 0, self.ready[np.maximum(ag, 0)], 0.0)
        if top:
            est = est + wait
        elif agent >= 0:
            mine = (ag == agent) | (ag < 0)
            if mine.any():
                cand, est = cand[mine], est[mine]
            else:
                est = est + wait
        return int(cand[int(np.argmin(est))])

    def save(self) -> tuple:
        return (self.state.copy(), self.values.copy(), self.ready.copy(), len(self.steps),
                set(self.banned), self.walk)

    def restore(self, saved: tuple) -> None:
        self.state, self.values, self.ready = saved[0].copy(), saved[1].copy(), saved[2].copy()
        del self.steps[saved[3]:]
        self.banned = set(saved[4])
        self.walk = saved[5]
        self.changed = True

    def achieve_protected(self, g: int, goals: list[int], limit: int) -> bool:
        """Achieve goal atom ``g`` such that the goal atoms made false so far
        (a vehicle that left its base) can still be made true again
        afterwards (every battery still takes its vehicle back): tried on a
        copy and forgotten; an achiever that fails the check is banned and
        the next agent's tried."""
        for _try in range(3):
            self.calls = 0
            held = [x for x in goals if self.state[x] and x != g]
            before = self.save()
            if not self.achieve(g, -1, True, limit):
                self.restore(before)
                return False
            lost = [x for x in held if not self.state[x]]
            # the owed atoms this attempt may have made harder: those whose
            # last check used an agent that acted now (or none)
            acted = {int(self.con.agent[a]) for a in self.steps[before[3]:]}
            check = [x for x in sorted(set(self.owed) | set(lost)) if not self.state[x]
                     and (x in lost or self.owed.get(x, -1) < 0 or self.owed[x] in acted)]
            if not check:
                return True
            after = self.save()
            back = True
            users = {}
            for x in check:
                self.calls = 0
                self.refresh()
                n = len(self.steps)
                if not self.achieve(x, -1, True, limit):
                    back = False
                    break
                users[x] = int(self.con.agent[self.steps[-1]]) if len(self.steps) > n else -1
            self.restore(after)
            if back:
                for x in lost:
                    self.owed.setdefault(x, -1)
                self.owed.update(users)
                return True
            used = self.steps[-1] if len(self.steps) > before[3] else -1
            self.restore(before)
            if used < 0:
                return False
            self.banned.add(used)
        return False

    def achieve(self, f: int, agent: int, top: bool, limit: int) -> bool:
        """Make fact ``f`` true (appending to the steps); False if it could
        not, with everything as it was (a failed achiever's steps are taken
        back: they may have spent an agent's battery)."""
        if self.state[f] or self.con.free[f]:
            return True
        if self.con.rules is not None and self.con.is_derived[f]:
            return self._derive(f, agent, limit)
        self.calls += 1
        if (f in self.stack or len(self.steps) >= limit or len(self.stack) > 50
                or self.calls > self.budget):
            return False
        self.stack.add(f)
        try:
            if self._achieve_by(f, agent, top, limit):
                return True
            if self.con.producers is None or self.produce:
                return False
            self.produce = True
            try:
                return self._achieve_by(f, agent, top, limit)
            finally:
                self.produce = False
        finally:
            self.stack.discard(f)

    def _achieve_by(self, f: int, agent: int, top: bool, limit: int) -> bool:
        tried: set[int] = set()
        # for a precondition, the consumer's agent's two best achievers, then
        # the best of any agent (a package the plane cannot reach comes by
        # truck)
        for choice in range(4 if top else 3):
            if choice == 2 and not top and agent < 0:
                return False
            a = self.choose(f, -1 if choice == 2 else agent, top, tried)
            if a < 0:
                return False
            saved = (self.state.copy(), self.values.copy(), self.ready.copy(),
                     len(self.steps), self.walk)
            if self._do(a, f, agent, limit, top):
                return True
            self.state, self.values, self.ready = saved[0], saved[1], saved[2]
            self.walk = saved[4]
            del self.steps[saved[3]:]
            self.changed = True
            tried.add(a)
        return False

    def make_numeric(self, key, idx: np.ndarray, coef: np.ndarray, const: float, op: int,
                     agent: int, limit: int) -> bool:
        """Make ``sum coef * value + const op 0`` true by the steps that move
        it the right way, ranked by the numeric h_add
        (:func:`planner.ga.heuristics.numeric.rank_movers`: facts once,
        repetitions counted): the cheapest is taken (its own conditions
        reached first), then repeated while it applies and the condition
        is short, then ranked anew (a market sold out: the next one).  A
        step that breaks a condition of :attr:`protect` is taken back.
        False, with everything as it was, if it could not.  ``key`` names
        the condition on the recursion's stack."""
        con = self.con
        m = idx >= 0
        idx, coef = idx[m], coef[m]
        if key in self.stack or self.calls > self.budget:
            return False
        self.stack.add(key)
        saved = self.save()
        cond = (idx, coef, const, op)
        try:
            while len(self.steps) < limit and self.calls <= self.budget:
                v = _lin(idx, coef, const, self.values)
                if _cmp(v, op) or v != v:
                    break
                if self.changed:
                    self.refresh()
                ranked = numeric.rank_movers(con, self.state, self.values, self.h, cond,
                                             self.jitter)
                done = False
                for _est, b, k in ranked[:3]:
                    before = self.save()
                    self.calls += 1
                    if self._do(b, -1, agent, limit) and self._kept() and \
                            numeric.direction(v, op) * (_lin(idx, coef, const, self.values) - v) > 0:
                        self._repeat(b, k - 1, cond, limit)
                        done = True
                        break
                    self.restore(before)
                if not done:
                    break
            if _cmp(_lin(idx, coef, const, self.values), op):
                return True
            self.restore(saved)
            return False
        finally:
            self.stack.discard(key)

    def _repeat(self, b: int, k: int, cond, limit: int) -> None:
        """Take step ``b`` up to ``k`` more times, while it applies as it is,
        ``cond`` is short and each one moves it without breaking a
        protected condition (the repetitions the numeric estimate counted,
        without a recursion each)."""
        idx, coef, const, op = cond
        ag = int(self.con.agent[b])
        for _ in range(k):
            v = _lin(idx, coef, const, self.values)
            if _cmp(v, op) or len(self.steps) >= limit or not self.applies(b):
                return
            before = self.save()
            self.take(b)
            self.changed = True
            self.steps.append(b)
            if ag >= 0:
                self.busy(ag, b)
            if not (self._kept() and
                    numeric.direction(v, op) * (_lin(idx, coef, const, self.values) - v) > 0):
                self.restore(before)
                return

    def _kept(self) -> bool:
        """Whether the numeric conditions made true so far and protected
        (:attr:`protect`) all still hold."""
        return all(numeric.holds(c, self.values) for c in self.protect)

    def _numeric_conditions(self, a: int, agent: int, limit: int) -> bool:
        """Make step ``a``'s numeric start conditions true, then its fact
        conditions again."""
        con, c = self.con, self.con.c
        vs = self.values.copy()
        con._set_duration(a, vs)
        for k in range(int(c.ncond_n[a, 0])):
            idx, coef, const = c.ncond_idx[a, 0, k], c.ncond_coef[a, 0, k], c.ncond_const[a, 0, k]
            op = int(c.ncond_op[a, 0, k])
            if (idx >= len(self.values) - 1).any():
                continue     # reads ?duration: the step's own, not a state's
            if not self.make_numeric(("n", a, k), idx, coef, float(const), op, agent, limit):
                return False
        return self._achieve_missing(a, agent, limit)

    def numeric_goals(self, limit: int) -> None:
        """Make the goal's numeric conditions true where the construction
        can (houses built until there are two), in the order of
        :func:`planner.ga.heuristics.numeric.goal_order`, each one made
        true kept so (:attr:`protect`); then the goal atoms their steps
        made false are reached again (the truck that went shopping drives
        back to the depot).  The step limit grows by the repetitions the
        numeric estimate counts (a counter to 50 takes 50 steps)."""
        con, c = self.con, self.con.c
        if con.producers is None:
            return
        conds = [numeric.condition(c, ("g", k)) for k in range(int(c.goal_nn[0]))]
        self.refresh()
        extra = 0
        for cond in conds:
            ranked = numeric.rank_movers(con, self.state, self.values, self.h, cond)
            extra += 2 * ranked[0][2] if ranked else 0
        limit += extra + 10 * len(conds)
        self.produce = True
        order = numeric.goal_order(con, self.state, self.values, self.h, conds)
        for _round in range(2):
            for k in order:
                if numeric.holds(conds[k], self.values):
                    continue
                self.calls = 0
                self.protect = [conds[j] for j in order
                                if j != k and numeric.holds(conds[j], self.values)]
                idx, coef, const, op = conds[k]
                self.make_numeric(("g", k), idx, coef, const, op, -1, limit)
            if all(numeric.holds(x, self.values) for x in conds):
                break
        self.protect = [x for x in conds if numeric.holds(x, self.values)]
        self.produce = False
        goals = [int(g) for g in con.goal]
        for g in goals:
            if self.state[g] or len(self.steps) >= limit:
                continue
            self.calls = 0
            self.refresh()
            if np.isfinite(self.h[g]):
                self.achieve_protected(g, goals, limit)
        self.protect = []

    def falsify(self, f: int, agent: int, limit: int) -> bool:
        """Make fact ``f`` false by one of the steps that delete it (the
        cheapest to reach, as :meth:`choose` estimates it, of any agent;
        ``agent`` does the steps its conditions need); False, with
        everything as it was, if none could."""
        if not self.state[f]:
            return True
        self.calls += 1
        key = -1 - f     # the stack holds facts to make true as f, false as -1 - f
        if (key in self.stack or len(self.steps) >= limit or len(self.stack) > 50
                or self.calls > self.budget):
            return False
        self.stack.add(key)
        try:
            tried: set[int] = set()
            for _choice in range(2):
                # any agent's: the step that frees a thing is seldom the
                # consumer's (the truck unloads what the plane will load)
                a = self.choose(f, -1, False, tried, cand=self.con.deleters(f))
                if a < 0:
                    return False
                saved = self.save()
                if self._do(a, -1, agent, limit) and not self.state[f]:
                    return True
                self.restore(saved)
                tried.add(a)
            return False
        finally:
            self.stack.discard(key)

    def _achieve_missing(self, a: int, agent: int, limit: int) -> bool:
        """Make step ``a``'s false positive conditions true, the costliest
        (by h_add) first, by ``agent`` where it can."""
        con = self.con
        missing = con.pre_list[a][~self.state[con.pre_list[a]]]
        if self.changed and len(missing):
            self.refresh()
        for p in missing[np.argsort(-self.h[missing], kind="stable")].tolist():
            if not self.achieve(p, agent, False, limit):
                return False
        return True

    def _allow(self, a: int, agent: int, limit: int) -> bool:
        """Make the facts step ``a`` forbids false, then its positive
        conditions true again."""
        con = self.con
        forbidden = con.neg_list[a]
        for n in forbidden[self.state[forbidden]].tolist():
            if not self.falsify(n, agent, limit):
                return False
        return self._achieve_missing(a, agent, limit)

    def _renew(self, a: int, agent: int, limit: int) -> bool:
        """A durative task's step ``a`` that the snap walk would not start
        (or whose over-all condition a running action's end would break
        while it runs): its over-all facts that hold now but that a pending
        end deletes are made true again by another achiever (a
        kiln fired again for the next bake: its first firing ends too
        soon).  The last one's achievers are tried in turn until ``a``
        starts after it (the longer firing, for the longer bake).  False,
        with everything as it was, when none is doomed so or none helps."""
        cond = self.con.c.cond_pos[a, 1].astype(np.int64)
        cond = cond[cond >= 0]
        doomed = np.unique(cond[snap.ending(self.walk)[cond] & self.walk.state.facts[cond]])
        if not len(doomed):
            return False
        saved = self.save()
        for i, f in enumerate(doomed.tolist()):
            self.calls += 1
            if f in self.stack or len(self.steps) >= limit or self.calls > self.budget:
                self.restore(saved)
                return False
            self.stack.add(f)
            try:
                tried: set[int] = set()
                for _choice in range(3):
                    b = self.choose(f, agent, False, tried)
                    if b < 0:
                        break
                    before = self.save()
                    if self._do(b, f, agent, limit) and (i < len(doomed) - 1 or self.applies(a)):
                        break
                    self.restore(before)
                    tried.add(b)
                else:
                    b = -1
                if b < 0:
                    self.restore(saved)
                    return False
            finally:
                self.stack.discard(f)
        return True

    def _derive(self, f: int, agent: int, limit: int) -> bool:
        """Make derived fact ``f`` true through one of its rules: the one whose
        false body facts are cheapest, its body reached the costliest first."""
        con = self.con
        self.calls += 1
        if f in self.stack or self.calls > self.budget:
            return False
        self.stack.add(f)
        try:
            if self.changed:
                self.refresh()
            rules = sorted(con.rules_of.get(f, []), key=lambda r: float(
                self.h[con.rule_body[r][~self.state[con.rule_body[r]]]].sum()))
            for r in rules[:2]:
                body = con.rule_body[r]
                if not np.isfinite(self.h[body]).all():
                    continue
                saved = self.save()
                for p in body[np.argsort(-self.h[body], kind="stable")].tolist():
                    if not self.achieve(p, agent, False, limit):
                        break
                if self.state[f]:
                    return True
                self.restore(saved)
            return False
        finally:
            self.stack.discard(f)

    def _do(self, a: int, f: int, agent: int, limit: int, top: bool = False) -> bool:
        con = self.con
        ag = int(con.agent[a])
        me = ag if ag >= 0 else agent
        pre = con.pre_list[a]
        if (~self.state[pre]).sum() < 2:
            if not self._conditions(a, me, limit, True):
                return False
        else:
            # the costliest first, else the cheapest first: the crate is
            # fetched after its place is cleared, when the hoist that
            # clears it would hold the crate by then.  A goal atom's
            # achiever gives the first order half the work left, so that a
            # failure there leaves the second its share
            saved = self.save()
            budget = self.budget
            if top:
                self.budget = self.calls + max(budget - self.calls, 0) // 2
            try:
                first = self._conditions(a, me, limit, True)
            finally:
                self.budget = budget
            if not first:
                self.restore(saved)
                if not self._conditions(a, me, limit, False):
                    return False
        if not self.applies(a):
            # the facts it forbids made false first (unload before loading
            # again; a delete may undo one of its conditions: reached again);
            # else the variant that applies here, if it too makes ``f`` true
            # (any, for a step taken for its deletes: f < 0)
            b = -1
            if self.walk is not None:
                saved = self.save()
                if self._renew(a, me, limit) and self.applies(a):
                    b = a
                else:
                    self.restore(saved)
            if b < 0 and con.neg_list is not None:
                saved = self.save()
                if self._allow(a, me, limit) and self.applies(a):
                    b = a
                else:
                    self.restore(saved)
            if b < 0 and self.produce and con.producers is not None and con.c.ncond_n[a, 0]:
                saved = self.save()
                if self._numeric_conditions(a, me, limit) and self.applies(a):
                    b = a
                else:
                    self.restore(saved)
            if b < 0:
                b = next((b for b in con.siblings.get(a, ())
                          if self.applies(b)
                          and (f < 0 or f in con.adds[b])), -1)
            if b < 0:
                return False
            a = b
        self.take(a)
        self.changed = True
        self.steps.append(a)
        if ag >= 0:
            self.busy(ag, a)
        return True

    def _conditions(self, a: int, me: int, limit: int, costly: bool) -> bool:
        """Make step ``a``'s false positive conditions true, by agent ``me``
        where it can: the costliest first (``costly``: cheap facts are
        reached last, just before use, as a later step clobbers them), else
        the cheapest first; each one reached is guarded (:attr:`guard`)
        while the next are reached, and a second pass reaches those undone
        on the way.  Not those that held before: a free hoist is taken to
        clear the crate below, and freed again after."""
        con = self.con
        held: list[int] = []
        try:
            for _attempt in range(2):
                pre = con.pre_list[a]
                missing = pre[~self.state[pre]]
                if len(missing) == 0:
                    break
                if self.changed:
                    self.refresh()
                h = self.h[missing]
                for p in missing[np.argsort(-h if costly else h, kind="stable")].tolist():
                    if not self.achieve(p, me, False, limit):
                        return False
                    self.guard[p] = self.guard.get(p, 0) + 1
                    held.append(p)
        finally:
            for p in held:
                self.guard[p] -= 1
                if not self.guard[p]:
                    del self.guard[p]
        return True

    def busy(self, ag: int, a: int) -> None:
        """Agent ``ag`` took step ``a``: its plan's duration so far grows by
        the step's duration, in the snap walk too.  Not the latest end of
        its overlapping steps: an agent whose steps overlapped then looked
        idle and took the next goal as well (satellite-time-simple 1-20,
        10 s: median ratio to LPG-td's makespan 0.741 against 0.649)."""
        self.ready[ag] += self.con.dur[a]

