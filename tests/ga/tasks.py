"""Small GroundTasks built by hand, for the genetic planner's tests.

``robots_task``: two robots carry two boxes between three rooms (STRIPS with
a negative precondition and an agent-free action).  ``rover_task``: a
durative task with numeric fluents: moves take ``distance / speed`` and use
energy, ``recharge`` restores it, a sample needs a free store.
``keys_task``: a durative task whose end conditions only other actions'
starts provide (the provider window of the snap walk).
``dense_rows``: random chromosomes over a few objects' tasks of a real task.
"""

from __future__ import annotations

import itertools

import numpy as np

from planner.grounding.task import (DURATION, Condition, DurationConstraint, Effect,
                                    GroundAction, GroundTask, LinearExpr, Metric,
                                    NumericCondition, NumericEffect)


def dense_rows(enc, objects, n: int, L: int, *, rng: np.random.Generator) -> np.ndarray:
    """``n`` random chromosomes of ``L`` genes over the tasks whose arguments
    are among ``objects`` (every task for ``"all"``), each opened by an agent
    gene: on a large task, rows whose steps meet (random rows over all its
    tasks hardly apply two steps that interact)."""
    tasks = [t for t, label in enumerate(enc.task_labels)
             if objects == "all" or set(label[1:-1].split()[1:]) <= set(objects) | {"?agent"}]
    pop = np.where(rng.random((n, L)) < 0.15, rng.integers(1, enc.n_agents + 1, (n, L)),
                   enc.task_gene(rng.choice(tasks, (n, L))))
    pop[rng.random((n, L)) < 0.15] = 0
    pop[:, 0] = rng.integers(1, enc.n_agents + 1, n)
    return pop.astype(np.int32)


def genes(task: GroundTask, enc, *labels: str) -> np.ndarray:
    """The chromosome of ``labels``: an agent's name is its agent gene,
    ``"name arg..."`` the task gene of that grounded action."""
    idx = task.action_index()
    out = []
    for lab in labels:
        if lab in enc.agents:
            out.append(enc.agent_gene(enc.agents.index(lab)))
        else:
            name, *args = lab.split()
            out.append(enc.task_gene(int(enc.action_task[idx[(name, tuple(args))][0]])))
    return np.array(out, dtype=np.int32)


def _i(xs) -> np.ndarray:
    return np.asarray(sorted(xs), dtype=np.int32)


class _Facts:
    def __init__(self, facts):
        self.facts = tuple(sorted(facts))
        self.index = {f: i for i, f in enumerate(self.facts)}

    def __call__(self, *names):
        return _i(self.index[(n[0], tuple(n[1:]))] for n in names)


def robots_task() -> GroundTask:
    robots, rooms, boxes = ("r1", "r2"), ("a", "b", "c"), ("x", "y")
    facts = ([("at", (r, l)) for r in robots for l in rooms]
             + [("box-at", (b, l)) for b in boxes for l in rooms]
             + [("holding", (r, b)) for r in robots for b in boxes]
             + [("free", (r,)) for r in robots] + [("lit", (l,)) for l in rooms])
    F = _Facts(facts)
    schemas = ("move", "pick", "drop", "light")
    params = ((("?r", ("robot",)), ("?from", ("room",)), ("?to", ("room",))),
              (("?r", ("robot",)), ("?b", ("box",)), ("?l", ("room",))),
              (("?r", ("robot",)), ("?b", ("box",)), ("?l", ("room",))),
              (("?l", ("room",)),))
    acts = []
    for r, f, t in itertools.product(robots, rooms, rooms):
        if f != t:
            acts.append(GroundAction("move", (r, f, t), 0, False,
                                     Condition(pos=F(("at", r, f)), neg=F(("at", r, t))),
                                     Condition(), Condition(),
                                     Effect(add=F(("at", r, t)), delete=F(("at", r, f))), Effect()))
    for r, b, l in itertools.product(robots, boxes, rooms):
        acts.append(GroundAction("pick", (r, b, l), 1, False,
                                 Condition(pos=F(("at", r, l), ("box-at", b, l), ("free", r),
                                                 ("lit", l))),
                                 Condition(), Condition(),
                                 Effect(add=F(("holding", r, b)),
                                        delete=F(("box-at", b, l), ("free", r))), Effect()))
        acts.append(GroundAction("drop", (r, b, l), 2, False,
                                 Condition(pos=F(("at", r, l), ("holding", r, b))),
                                 Condition(), Condition(),
                                 Effect(add=F(("box-at", b, l), ("free", r)),
                                        delete=F(("holding", r, b))), Effect()))
    for l in rooms:
        acts.append(GroundAction("light", (l,), 3, False, Condition(neg=F(("lit", l))),
                                 Condition(), Condition(), Effect(add=F(("lit", l))), Effect()))
    acts.sort(key=lambda a: (a.name, a.args))
    init = np.zeros(len(F.facts), dtype=bool)
    init[F(("at", "r1", "a"), ("at", "r2", "c"), ("box-at", "x", "a"), ("box-at", "y", "c"),
           ("free", "r1"), ("free", "r2"), ("lit", "a"))] = True
    goal = (Condition(pos=F(("box-at", "x", "b"), ("box-at", "y", "b"))),)
    objects = tuple(sorted([(r, ("robot", "object")) for r in robots]
                           + [(l, ("room", "object")) for l in rooms]
                           + [(b, ("box", "object")) for b in boxes]))
    return GroundTask("robots", "robots-1", F.facts, (), init, np.zeros(0), goal, tuple(acts),
                      objects, schemas, params)


def rover_task() -> GroundTask:
    rovers, places = ("u1", "u2"), ("p0", "p1", "p2")
    facts = ([("at", (r, p)) for r in rovers for p in places]
             + [("sampled", (p,)) for p in places] + [("empty", (r,)) for r in rovers]
             + [("full", (r,)) for r in rovers])
    F = _Facts(facts)
    fluents = tuple(sorted([("energy", (r,)) for r in rovers] + [("speed", (r,)) for r in rovers]
                           + [("used", ())]))
    fi = {f: i for i, f in enumerate(fluents)}
    dist = {("p0", "p1"): 10.0, ("p1", "p2"): 6.0, ("p0", "p2"): 12.0}
    acts = []
    for r, a, b in itertools.product(rovers, places, places):
        if a == b:
            continue
        d = dist.get((a, b)) or dist[(b, a)]
        e, u = fi[("energy", (r,))], fi[("used", ())]
        speed = 2.0 if r == "u1" else 1.0  # folded static speed
        acts.append(GroundAction(
            "navigate", (r, a, b), 0, True,
            Condition(pos=F(("at", r, a)),
                      numeric=(NumericCondition(LinearExpr(_i([e]), np.array([1.0]), -d), ">=",
                                                f"(>= (energy {r}) {d})"),)),
            Condition(), Condition(),
            Effect(delete=F(("at", r, a)),
                   numeric=(NumericEffect(e, "decrease", LinearExpr(const=d)),
                            NumericEffect(u, "increase", LinearExpr(const=d)))),
            Effect(add=F(("at", r, b))),
            (DurationConstraint("=", LinearExpr(const=d / speed)),)))
    for r, p in itertools.product(rovers, places):
        acts.append(GroundAction(
            "sample", (r, p), 1, True,
            Condition(pos=F(("empty", r))), Condition(pos=F(("at", r, p))), Condition(),
            Effect(delete=F(("empty", r))), Effect(add=F(("sampled", p), ("full", r))),
            (DurationConstraint("=", LinearExpr(const=3.0)),)))
        acts.append(GroundAction(
            "unload", (r, p), 2, True,
            Condition(pos=F(("full", r))), Condition(), Condition(pos=F(("at", r, p))),
            Effect(delete=F(("full", r))), Effect(add=F(("empty", r))),
            (DurationConstraint("=", LinearExpr(const=1.0)),)))
    for r in rovers:
        e = fi[("energy", (r,))]
        acts.append(GroundAction(
            "recharge", (r,), 3, True,
            Condition(numeric=(NumericCondition(LinearExpr(_i([e]), np.array([1.0]), -20.0),
                                                "<=", f"(<= (energy {r}) 20)"),)),
            Condition(), Condition(),
            Effect(), Effect(numeric=(NumericEffect(e, "increase",
                                                    LinearExpr(_i([DURATION]), np.array([2.0]),
                                                               0.0)),)),
            (DurationConstraint(">=", LinearExpr(const=5.0)),
             DurationConstraint("<=", LinearExpr(const=10.0)))))
    acts.sort(key=lambda a: (a.name, a.args))
    init = np.zeros(len(F.facts), dtype=bool)
    init[F(("at", "u1", "p0"), ("at", "u2", "p2"), ("empty", "u1"), ("empty", "u2"))] = True
    vals = np.zeros(len(fluents))
    vals[fi[("energy", ("u1",))]] = 15.0
    vals[fi[("energy", ("u2",))]] = 30.0
    vals[fi[("speed", ("u1",))]] = 2.0
    vals[fi[("speed", ("u2",))]] = 1.0
    goal = (Condition(pos=F(("sampled", "p1"), ("sampled", "p2"))),)
    objects = tuple(sorted([(r, ("rover", "object")) for r in rovers]
                           + [(p, ("place", "object")) for p in places]))
    params = ((("?r", ("rover",)), ("?a", ("place",)), ("?b", ("place",))),
              (("?r", ("rover",)), ("?p", ("place",))),
              (("?r", ("rover",)), ("?p", ("place",))),
              (("?r", ("rover",)),))
    metric = Metric("minimize", LinearExpr(_i([fi[("used", ())]]), np.array([1.0]), 0.0))
    return GroundTask("rovers", "rovers-1", F.facts, fluents, init, vals, goal, tuple(acts),
                      objects, ("navigate", "sample", "unload", "recharge"), params,
                      metric=metric, durative=True)


def keys_task() -> GroundTask:
    """A worker uses a key on a door: ``use`` needs at its end the key held
    and the door quiet.  ``hold`` makes the key held from its start to its
    end (a provider its end takes away: ``use`` must end inside it),
    ``hush`` makes a noisy door quiet likewise (the negative polarity),
    ``oil`` for good (a provider that takes nothing away).  Key k2's hold is
    shorter than a use (it starts late enough to hold the use's end), k3's
    too short to hold any end inside it."""
    keys, doors = ("k1", "k2", "k3"), ("d1", "d2")
    facts = ([("held", (k,)) for k in keys] + [("noisy", (d,)) for d in doors]
             + [("done", (k, d)) for k in keys for d in doors])
    F = _Facts(facts)
    const = {"hold": {"k1": 4.0, "k2": 1.5, "k3": 0.015}, "use": 2.0, "hush": 3.0, "oil": 1.0}
    acts = []

    def dur(x: float) -> tuple[DurationConstraint, ...]:
        return (DurationConstraint("=", LinearExpr(const=x)),)

    for k in keys:
        acts.append(GroundAction("hold", (k,), 0, True, Condition(neg=F(("held", k))),
                                 Condition(), Condition(), Effect(add=F(("held", k))),
                                 Effect(delete=F(("held", k))), dur(const["hold"][k])))
    for d in doors:
        acts.append(GroundAction("hush", (d,), 1, True, Condition(pos=F(("noisy", d))),
                                 Condition(), Condition(), Effect(delete=F(("noisy", d))),
                                 Effect(add=F(("noisy", d))), dur(const["hush"])))
        acts.append(GroundAction("oil", (d,), 2, True, Condition(), Condition(), Condition(),
                                 Effect(delete=F(("noisy", d))), Effect(), dur(const["oil"])))
    for k, d in itertools.product(keys, doors):
        acts.append(GroundAction("use", (k, d), 3, True, Condition(neg=F(("done", k, d))),
                                 Condition(), Condition(pos=F(("held", k)), neg=F(("noisy", d))),
                                 Effect(), Effect(add=F(("done", k, d))), dur(const["use"])))
    acts.sort(key=lambda a: (a.name, a.args))
    init = np.zeros(len(F.facts), dtype=bool)
    init[F(("noisy", "d1"))] = True
    goal = (Condition(pos=F(("done", "k1", "d1"), ("done", "k2", "d2"))),)
    objects = tuple(sorted([(k, ("key", "object")) for k in keys]
                           + [(d, ("door", "object")) for d in doors]))
    params = ((("?k", ("key",)),), (("?d", ("door",)),), (("?d", ("door",)),),
              (("?k", ("key",)), ("?d", ("door",))))
    return GroundTask("keys", "keys-1", F.facts, (), init, np.zeros(0), goal, tuple(acts),
                      objects, ("hold", "hush", "oil", "use"), params, durative=True)


def rover_model_and_genes():
    """The rover task's fitness model and a function from step labels
    ('u1' for an agent gene, 'navigate u1 p0 p1' for a task gene) to genes."""
    from planner.ga import GAConfig, prepare

    task = rover_task()
    model = prepare(task, GAConfig())
    enc = model.encoding
    table = task.action_index()

    def genes(*labels):
        out = []
        for lab in labels:
            if " " not in lab:
                out.append(enc.agent_gene(enc.agents.index(lab)))
                continue
            name, *args = lab.split()
            out.append(enc.task_gene(int(enc.action_task[table[(name, tuple(args))][0]])))
        return np.asarray(out, dtype=np.int32)

    return model, genes
