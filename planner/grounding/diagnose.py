"""Why a plan step is not an action of the grounded task.

The grounder keeps only the actions that can ever apply; a plan that names
another one gets an explanation from :func:`diagnose_instance`, in the order
a student would check: is the action known, are there as many arguments as
parameters, is each argument an object of the right type, is a static
precondition false, is a precondition fact unreachable.
"""

from __future__ import annotations

from planner.grounding.grounder import build_context, instantiate
from planner.grounding.normalize import DNFTooLarge, dnf, nnf
from planner.grounding.task import GroundTask
from planner.pddl import model as M


def _reachable_names(task: GroundTask) -> set[tuple[str, tuple[str, ...]]]:
    """Facts true initially or added by some action of the task."""
    ids = set(int(i) for i in task.init.nonzero()[0])
    for a in task.actions:
        for eff in (a.start_effect, a.end_effect):
            ids.update(int(i) for i in eff.add)
            for ce in eff.conditional:
                ids.update(int(i) for i in ce.effect.add)
    return {task.facts[i] for i in ids}


def _fact_text(key) -> str:
    return "(" + " ".join((key[0],) + tuple(key[1])) + ")"


def diagnose_instance(domain: M.Domain, problem: M.Problem, task: GroundTask, name: str,
                      args: tuple[str, ...] | list[str]) -> str:
    """Why the plan step ``(name args)`` can never apply, in one sentence or two.

    Parameters
    ----------
    domain, problem:
        The lifted model the task was grounded from.
    task:
        The grounded task.
    name, args:
        The step as a plan writes it (any case).
    """
    name = name.lower()
    args = tuple(a.lower() for a in args)
    label = "(" + " ".join((name,) + args) + ")"
    schema = next((s for s in domain.actions if s.name == name), None)
    if schema is None:
        known = ", ".join(s.name for s in domain.actions)
        return f"{label}: unknown action '{name}'; the domain's actions are: {known}"
    params = schema.parameters
    sig = " ".join(f"{p.name} - {p.types[0] if len(p.types) == 1 else '(either ' + ' '.join(p.types) + ')'}"
                   for p in params)
    if len(args) != len(params):
        return (f"{label}: action '{name}' takes {len(params)} argument"
                f"{'' if len(params) == 1 else 's'} ({sig}), the step gives {len(args)}")
    types_of = dict(task.objects)
    for i, (a, p) in enumerate(zip(args, params), start=1):
        own = types_of.get(a)
        if own is None:
            return f"{label}: argument {i}, '{a}', is not an object of the problem"
        if not any(t in own for t in p.types):
            want = " or ".join(p.types)
            return (f"{label}: argument {i}, '{a}', is a {own[0]} but {p.name} must be "
                    f"a {want}")
    if any(a.name == name and a.args == args for a in task.actions):
        return f"{label} is an action of the task"

    ctx = build_context(domain, problem)
    binding = dict(zip((p.name for p in params), args))
    if isinstance(schema, M.DurativeAction):
        parts = [(f"'at {tf.when}' condition" if tf.when != "all" else "'over all' condition",
                  tf.formula) for tf in schema.conditions]
    else:
        parts = [("precondition", schema.precondition)]
    reachable = _reachable_names(task)
    reasons: list[str] = []
    for where, f in parts:
        try:
            alts = dnf(instantiate(nnf(f), binding, ctx, keep_static=True))
        except DNFTooLarge:
            continue
        if not alts:
            reasons.append(f"its {where} is contradictory")
            break
        per_alt = []
        for conj in alts:
            why = [f"the static {where} {text} is false (static facts are fixed by "
                   ":init and no action changes them)"
                   for text, positive, value in conj.static if value != positive]
            why += [f"the {where} {_fact_text(k)} can never become true (no "
                    "action reachable from the initial state adds it)"
                    for k in sorted(conj.pos) if k not in reachable]
            per_alt.append(why)
        if all(per_alt):
            if len(per_alt) == 1:
                reasons.extend(per_alt[0])
            else:
                reasons.append("no alternative of its " + where + " can hold: "
                               + "; or ".join(w[0] for w in per_alt))
    if reasons:
        return f"{label} can never apply: " + "; ".join(reasons)
    return (f"{label} can never apply: its conditions cannot all hold together in any "
            "state reachable from the initial state")

