"""Small GroundTasks built by hand, for validator tests that need no parser."""

from __future__ import annotations

import numpy as np

from planner.grounding.task import (DURATION, Condition, DurationConstraint, Effect, GroundAction,
                                    GroundTask, LinearExpr, Metric, NumericCondition,
                                    NumericEffect)


def ids(*xs: int) -> np.ndarray:
    return np.array(xs, dtype=np.int32)


def lin(const: float = 0.0, **terms: float) -> LinearExpr:
    """``lin(5, f0=1, d=-1)``: 5 + x[0] - ?duration (keys f<i> or d)."""
    index = [DURATION if k == "d" else int(k[1:]) for k in terms]
    return LinearExpr(np.array(index, dtype=np.int32), np.array(list(terms.values()), dtype=float),
                      const)


def cond(pos=(), neg=(), numeric=()) -> Condition:
    return Condition(ids(*pos), ids(*neg), tuple(numeric))


def eff(add=(), delete=(), numeric=()) -> Effect:
    return Effect(ids(*add), ids(*delete), tuple(numeric))


def instant(name, args=(), pre=(), add=(), delete=(), neg=(), numeric_pre=(), numeric=(),
            schema=0) -> GroundAction:
    return GroundAction(name, tuple(args), schema, False, cond(pre, neg, numeric_pre), cond(),
                        cond(), eff(add, delete, numeric), eff())


def durative(name, args=(), duration=1.0, start=(), overall=(), end=(), start_add=(),
             start_del=(), end_add=(), end_del=(), start_numeric=(), end_numeric=(), schema=0,
             op="=", duration_expr=None) -> GroundAction:
    value = duration_expr if duration_expr is not None else lin(duration)
    return GroundAction(name, tuple(args), schema, True, cond(start), cond(overall), cond(end),
                        eff(start_add, start_del, start_numeric), eff(end_add, end_del, end_numeric),
                        (DurationConstraint(op, value),))


def task(facts, init, goal, actions, fluents=(), values=(), metric=None, durative_=False,
         objects=()) -> GroundTask:
    """facts: names; init/goal: names (goal names may start with 'not ')."""
    index = {f: i for i, f in enumerate(facts)}
    init_arr = np.zeros(len(facts), dtype=bool)
    init_arr[[index[f] for f in init]] = True
    pos = [index[g] for g in goal if not g.startswith("not ")]
    neg = [index[g[4:]] for g in goal if g.startswith("not ")]
    schemas = tuple(dict.fromkeys(a.name for a in actions))
    acts = tuple(sorted((GroundAction(a.name, a.args, schemas.index(a.name), a.durative, a.start,
                                      a.overall, a.end, a.start_effect, a.end_effect, a.duration)
                         for a in actions), key=lambda a: (a.name, a.args)))
    params = tuple(tuple((f"?x{i}", ("object",)) for i in range(len(next(
        a for a in acts if a.name == s).args))) for s in schemas)
    return GroundTask(
        domain_name="hand", problem_name="hand-1",
        facts=tuple((f, ()) for f in facts), fluents=tuple((f, ()) for f in fluents),
        init=init_arr, init_values=np.array(values, dtype=float),
        goal=(cond(pos, neg),), actions=acts,
        objects=tuple((o, ("object",)) for o in objects), schemas=schemas,
        schema_parameters=params, metric=metric, durative=durative_)


def pq_task(**kw) -> GroundTask:
    """A sequential task: a makes p from q, b makes g from p and deletes q, c needs not-q."""
    actions = [instant("a", pre=[1], add=[0]),               # q -> p
               instant("b", pre=[0], add=[2], delete=[1]),   # p -> g, not q
               instant("c", neg=[1], add=[3])]               # not q -> r
    return task(["p", "q", "g", "r"], ["q"], ["g"], actions, **kw)


def numeric_task() -> GroundTask:
    """fuel (f0) and used (f1): go needs fuel >= 5, uses 5; refill assigns 10; bad reads f2 (undefined)."""
    go = instant("go", add=[0],
                 numeric_pre=[NumericCondition(lin(-5, f0=1), ">=", "(>= (fuel) 5)")],
                 numeric=[NumericEffect(0, "decrease", lin(5), "(decrease (fuel) 5)"),
                          NumericEffect(1, "increase", lin(5), "(increase (used) 5)")])
    bad = instant("bad", add=[0], numeric=[NumericEffect(1, "increase", lin(0, f2=1),
                                                         "(increase (used) (ghost))")])
    halve = instant("halve", numeric=[NumericEffect(0, "scale-down", lin(0), "(scale-down (fuel) 0)")])
    return task(["moved"], [], ["moved"], [go, bad, halve], fluents=["fuel", "used", "ghost"],
                values=[7.0, 0.0, float("nan")],
                metric=Metric("minimize", lin(0, f1=1), "(used)"))


def temporal_task() -> GroundTask:
    """Facts p q r g.  make-p: at start q, at end p.  use-p: at start p, at end g.
    hold-p: over all p, at end g.  eat-p: at start p, deletes p at start.
    flex: duration <= 2."""
    p, q, r, g = 0, 1, 2, 3
    acts = [durative("make-p", start=[q], end_add=[p]),
            durative("use-p", start=[p], end_add=[g]),
            durative("hold-p", overall=[p], end_add=[g]),
            durative("eat-p", start=[p], start_del=[p]),
            durative("need-end", end=[r], end_add=[g]),
            durative("flex", start=[q], end_add=[g], duration=2.0, op="<=")]
    return task(["p", "q", "r", "g"], ["q"], ["g"], acts, durative_=True)
