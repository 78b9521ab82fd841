"""What the grounded task says about the model: the explanations.

The grounder keeps only the actions that can ever apply (reachability
ignoring deletes).  That answers three questions a user asks:

* Why is a plan step not an action of the task?  :func:`diagnose_instance`,
  in the order a student would check: is the action known, are there as many
  arguments as parameters, is each argument an object of the right type, is
  a static precondition false, is a precondition fact unreachable.
* Can the goal be reached at all?  :func:`unsolvable_reason`: a goal atom
  that is false initially and that no kept action adds is unreachable even
  ignoring deletes, so no search can succeed and none is needed.
* Which parts of the domain are dead?  :func:`grounding_warnings`: a schema
  that grounds to no action, a goal atom with no achiever, each with its
  position in the files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.errors import PlannerWarning, SourceSpan
from planner.grounding.grounder import build_context, instantiate
from planner.grounding.normalize import DNFTooLarge, dnf, nnf
from planner.grounding.task import GroundTask
from planner.pddl import model as M

Key = tuple[str, tuple[str, ...]]

#: dead schemas explained one by one; more are summed up in one warning
_MAX_DEAD = 5


def _effects(task: GroundTask):
    """Every effect of the task, conditional parts included."""
    for a in task.actions:
        for eff in (a.start_effect, a.end_effect):
            yield eff
            for ce in eff.conditional:
                yield ce.effect


def _ids(task: GroundTask, part: str) -> np.ndarray:
    """bool[F]: the facts some effect of the task adds (or deletes); with
    PDDL 2.2, a timed literal's too, and every derived fact (its rules may
    make it true or false; the grounder kept only those they can reach)."""
    out = np.zeros(task.num_facts, dtype=bool)
    chunks = [getattr(e, part) for e in _effects(task)]
    if chunks:
        out[np.concatenate(chunks).astype(np.intp)] = True
    if task.timed is not None:
        want = task.timed.add if part == "add" else ~task.timed.add
        out[task.timed.fact[want]] = True
    if task.derived is not None:
        out |= task.derived.derived
    return out


def _reachable_names(task: GroundTask) -> set[Key]:
    """Facts true initially or added by some action of the task."""
    return {task.facts[i] for i in np.flatnonzero(task.init | _ids(task, "add"))}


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
        local = getattr(schema, "local_vars", ())
        vars_note = (f"; its last {len(local)} are its PDDL 1.2 :vars, which a step names too"
                     if local else "")
        return (f"{label}: action '{name}' takes {len(params)} argument"
                f"{'' if len(params) == 1 else 's'} ({sig}), the step gives {len(args)}"
                f"{vars_note}")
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



# ------------------------------------------------------------ reachability
@dataclass(frozen=True)
class _GoalFault:
    """A goal literal that no state reachable ignoring deletes satisfies."""

    key: Key
    positive: bool
    alternative: int

    def text(self) -> str:
        atom = _fact_text(self.key)
        return atom if self.positive else f"(not {atom})"

    def why(self) -> str:
        if self.positive:
            return (f"the goal atom {self.text()} is unreachable even ignoring deletes "
                    "(it is false initially and no action adds it)")
        return (f"the goal {self.text()} cannot hold: {_fact_text(self.key)} is true "
                "initially and no action deletes it")


def _goal_faults(task: GroundTask) -> list[list[_GoalFault]]:
    """Per goal alternative (the goal's DNF), its unreachable literals."""
    added, deleted = _ids(task, "add"), _ids(task, "delete")
    out = []
    for k, alt in enumerate(task.goal):
        faults = [_GoalFault(task.facts[i], True, k) for i in alt.pos
                  if not (task.init[i] or added[i])]
        faults += [_GoalFault(task.facts[i], False, k) for i in alt.neg
                   if task.init[i] and not deleted[i]]
        out.append(faults)
    return out


def unsolvable_reason(task: GroundTask, domain: M.Domain | None = None,
                      problem: M.Problem | None = None) -> str | None:
    """Why no plan can reach the goal of ``task``, or None when one may.

    Sound, not complete: it only looks at each goal literal alone, in the
    relaxation that ignores deletes (the one the grounder computed), so
    ``None`` does not promise a plan.  With the model, a goal that a false
    static literal decides is named by that literal.

    >>> unsolvable_reason(task)  # doctest: +SKIP
    'unsolvable: the goal atom (at p1 l2) is unreachable even ignoring deletes'
    """
    if not task.goal:
        static = _false_static_goal(domain, problem) if problem is not None else None
        if static is not None:
            return (f"unsolvable: the static goal {static} is false (static facts are "
                    "fixed by :init and no action changes them)")
        return ("unsolvable: the goal is false in every state (a static goal atom is false "
                "initially, or the goal contradicts itself)")
    faults = _goal_faults(task)
    if not all(faults):
        return None
    if len(faults) == 1:
        first = faults[0][0]
        more = len(faults[0]) - 1
        tail = f" (and {more} more goal literal{'s' if more > 1 else ''})" if more else ""
        if first.positive:
            return (f"unsolvable: the goal atom {first.text()} is unreachable even ignoring "
                    f"deletes{tail}")
        return f"unsolvable: {first.why()}{tail}"
    return ("unsolvable: every alternative of the goal needs a literal that is "
            "unreachable even ignoring deletes: " + "; ".join(f[0].text() for f in faults))


def _false_static_goal(domain: M.Domain, problem: M.Problem) -> str | None:
    """The first false static literal of the goal when every alternative of
    the goal has one (``(key hall)``, ``(not (road a b))``), else None."""
    try:
        alts = dnf(instantiate(nnf(problem.goal), {}, build_context(domain, problem),
                               keep_static=True))
    except DNFTooLarge:
        return None
    false = [[text for text, positive, value in alt.static if value != positive]
             for alt in alts]
    if not false or not all(false):
        return None
    return false[0][0]


def _atom_span(f: M.Formula, key: Key) -> SourceSpan | None:
    """The span of the ground atom ``key`` written in formula ``f``."""
    if isinstance(f, M.Atom):
        if f.predicate == key[0] and all(isinstance(t, M.Constant) for t in f.args) \
                and tuple(t.name for t in f.args) == key[1]:
            return f.span
        return None
    parts: tuple = ()
    if isinstance(f, (M.And, M.Or)):
        parts = f.parts
    elif isinstance(f, M.Not):
        parts = (f.arg,)
    elif isinstance(f, M.Imply):
        parts = (f.antecedent, f.consequent)
    for p in parts:
        span = _atom_span(p, key)
        if span is not None:
            return span
    return None


def _conditions(schema: M.Schema) -> list[tuple[str, M.Formula]]:
    if isinstance(schema, M.DurativeAction):
        return [("at start" if c.when == "start" else "at end" if c.when == "end"
                 else "over all", c.formula) for c in schema.conditions]
    return [("precondition", schema.precondition)]


def _top_atoms(f: M.Formula):
    """The atoms of the top-level conjunction of ``f``."""
    if isinstance(f, M.Atom):
        if f.predicate != "=":
            yield f
    elif isinstance(f, M.And):
        for p in f.parts:
            yield from _top_atoms(p)


def _matches(atom: M.Atom, params: dict[str, tuple[str, ...]], facts: dict[str, list],
             types_of: dict[str, tuple[str, ...]]) -> bool:
    """Does some fact fit ``atom`` with its variables bound to objects of
    their parameter types (repeated variables to one object)?"""
    for args in facts.get(atom.predicate, ()):
        if len(args) != len(atom.args):
            continue
        bound: dict[str, str] = {}
        for term, obj in zip(atom.args, args):
            if isinstance(term, M.Constant):
                ok = term.name == obj
            elif term.name in params:
                ok = (bound.setdefault(term.name, obj) == obj
                      and any(t in types_of.get(obj, ()) for t in params[term.name]))
            else:  # a quantified variable: not checked here
                ok = True
            if not ok:
                break
        else:
            return True
    return False


def _why_no_action(schema: M.Schema, task: GroundTask, facts: dict[str, list]
                   ) -> tuple[str, SourceSpan | None, bool]:
    """Why ``schema`` grounds to no action, where, and whether that is only
    a note: a parameter type without objects means that the domain serves
    more problems than this one; a condition no reachable fact matches, that
    the files may not say what their author meant (a warning)."""
    types_of = dict(task.objects)
    params = {p.name: p.types for p in schema.parameters}
    for p in schema.parameters:
        if not any(any(t in own for t in p.types) for own in types_of.values()):
            want = " or ".join(f"'{t}'" for t in p.types)
            return (f"no object of the problem is of type {want} (parameter {p.name})",
                    p.span, True)
    for where, f in _conditions(schema):
        for atom in _top_atoms(f):
            if not _matches(atom, params, facts, types_of):
                text = "(" + " ".join((atom.predicate,) + tuple(t.name for t in atom.args)) + ")"
                return (f"its {where} {text} matches no fact that is true initially or "
                        "added by a reachable action"), atom.span, False
    return ("its conditions never hold together in a state reachable ignoring deletes",
            schema.span, False)


def grounding_warnings(domain: M.Domain, problem: M.Problem, task: GroundTask
                       ) -> tuple[PlannerWarning, ...]:
    """Dead parts found by grounding, each at its place in the files.

    * a schema that grounds to no action, with the first reason found: a
      parameter type without objects (a note, ``PlannerWarning.note``: the
      domain serves more problems than this one), a condition atom no
      reachable fact matches (a warning);
    * a goal literal no state reachable ignoring deletes satisfies (no
      achiever), even when another alternative of the goal may hold.
    """
    out: list[PlannerWarning] = []
    used = {a.schema for a in task.actions}
    dead = [i for i in range(len(domain.actions)) if i not in used]
    if dead:
        facts: dict[str, list] = {}
        for pred, args in _reachable_names(task) | {
                (a.predicate, tuple(t.name for t in a.args)) for a in problem.init}:
            facts.setdefault(pred, []).append(args)
        found = [(i, *_why_no_action(domain.actions[i], task, facts)) for i in dead]
        for note in (False, True):
            group = [f for f in found if f[3] is note]
            for i, why, span, _ in group[:_MAX_DEAD]:
                schema = domain.actions[i]
                kind = "durative action" if isinstance(schema, M.DurativeAction) else "action"
                out.append(PlannerWarning(f"{kind} '{schema.name}' grounds to no action: {why}",
                                          span or schema.span, note=note))
            if len(group) > _MAX_DEAD:
                rest = [domain.actions[f[0]].name for f in group[_MAX_DEAD:]]
                names = ", ".join(rest[:3]) + (", ..." if len(rest) > 3 else "")
                out.append(PlannerWarning(f"{len(rest)} more schemas ground to no action "
                                          f"({names})", domain.actions[group[_MAX_DEAD][0]].span,
                                          note=note))
    said: set[tuple[Key, bool]] = set()
    for alt in _goal_faults(task):
        for fault in alt:
            if (fault.key, fault.positive) in said:
                continue
            said.add((fault.key, fault.positive))
            span = _atom_span(problem.goal, fault.key) or problem.goal.span
            out.append(PlannerWarning(f"{fault.why()}", span, ("goal",)))
    return tuple(out)
