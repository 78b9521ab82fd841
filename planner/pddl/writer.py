"""PDDL text from the lifted model: a problem written back to a file.

Re-planning writes the state of a mission at its re-planning time as a
problem file (``planner replan --state-out``), so that anyone can check
the new plan against it with VAL; the file is also what the new search
reads (written, then parsed again), so the two cannot disagree.  Numbers
are written with ``repr`` precision: a value read back is the value written.
"""

from __future__ import annotations

import numpy as np

from planner.pddl import model as m


def _num(x: float) -> str:
    """A number as PDDL reads it: integers without a point, else the shortest
    digits that read back as the same double, positional (VAL reads no
    exponents)."""
    if float(x).is_integer() and abs(x) < 1e15:
        return str(int(x))
    return np.format_float_positional(float(x), trim="-")


def term_text(t: m.Term) -> str:
    return t.name


def atom_text(a: m.Atom) -> str:
    return "(" + " ".join((a.predicate,) + tuple(term_text(t) for t in a.args)) + ")"


def fluent_text(f: m.FluentRef) -> str:
    return "(" + " ".join((f.function,) + tuple(term_text(t) for t in f.args)) + ")"


def _typed(names: tuple[m.TypedName, ...]) -> str:
    def one(t: m.TypedName) -> str:
        if t.types == (m.OBJECT,):
            return t.name
        ty = t.types[0] if len(t.types) == 1 else "(either " + " ".join(t.types) + ")"
        return f"{t.name} - {ty}"
    return " ".join(one(t) for t in names)


def num_text(e: m.NumExpr) -> str:
    """A numeric expression (a metric, a comparison's side)."""
    if isinstance(e, m.Number):
        return _num(e.value)
    if isinstance(e, m.FluentRef):
        return fluent_text(e)
    if isinstance(e, m.TotalTime):
        return "(total-time)"
    if isinstance(e, m.DurationRef):
        return "?duration"
    if isinstance(e, m.BinaryOp):
        return f"({e.op} {num_text(e.lhs)} {num_text(e.rhs)})"
    if isinstance(e, m.Negate):
        return f"(- {num_text(e.arg)})"
    if isinstance(e, m.IsViolated):
        return f"(is-violated {e.name})"
    raise TypeError(f"not a numeric expression: {e!r}")


def formula_text(f: m.Formula) -> str:
    """A goal formula (any of the model's formulas)."""
    if isinstance(f, m.Atom):
        return atom_text(f)
    if isinstance(f, m.Not):
        return f"(not {formula_text(f.arg)})"
    if isinstance(f, m.And):
        return "(and " + " ".join(formula_text(p) for p in f.parts) + ")" if f.parts else "(and)"
    if isinstance(f, m.Or):
        return "(or " + " ".join(formula_text(p) for p in f.parts) + ")"
    if isinstance(f, m.Imply):
        return f"(imply {formula_text(f.antecedent)} {formula_text(f.consequent)})"
    if isinstance(f, (m.Exists, m.Forall)):
        word = "exists" if isinstance(f, m.Exists) else "forall"
        return f"({word} ({_typed(f.variables)}) {formula_text(f.body)})"
    if isinstance(f, m.Comparison):
        return f"({f.op} {num_text(f.lhs)} {num_text(f.rhs)})"
    raise TypeError(f"not a formula: {f!r}")


def preference_text(p: m.Preference) -> str:
    """A preference as written in a goal: its forall around it."""
    text = f"(preference {p.name + ' ' if p.name else ''}{formula_text(p.body)})"
    if p.when is not None:
        text = f"({'over all' if p.when == 'all' else 'at ' + p.when} {text})"
    return f"(forall ({_typed(p.variables)}) {text})" if p.variables else text


def constraint_text(c: m.ConstraintGD) -> str:
    """A PDDL 3 state-trajectory constraint as written in ``:constraints``:
    ``(within 10 (f))``, ``(forall (?x - t) ...)``, ``(preference p ...)``."""
    if isinstance(c, m.ConstraintForall):
        return f"(forall ({_typed(c.variables)}) {constraint_text(c.body)})"
    if isinstance(c, m.ConstraintPreference):
        body = (constraint_text(c.parts[0]) if len(c.parts) == 1 else
                "(and " + " ".join(constraint_text(x) for x in c.parts) + ")")
        return f"(preference {c.name + ' ' if c.name else ''}{body})"
    word = "at end" if c.op == "at-end" else c.op
    parts = [_num(t) for t in c.times] + [formula_text(f) for f in c.formulas]
    return f"({word} {' '.join(parts)})"


def problem_text(problem: m.Problem, *, header: str = "") -> str:
    """The problem as a PDDL file: ``header`` lines become ``;`` comments."""
    out = [f"; {line}".rstrip() for line in header.splitlines()]
    out.append(f"(define (problem {problem.name})")
    out.append(f"  (:domain {problem.domain_name})")
    if problem.requirements:
        out.append("  (:requirements " + " ".join(":" + r for r in problem.requirements) + ")")
    if problem.objects:
        out.append("  (:objects")
        by_type: dict[tuple[str, ...], list[str]] = {}
        for o in problem.objects:
            by_type.setdefault(o.types, []).append(o.name)
        for types, names in by_type.items():
            out.append("    " + _typed(tuple(m.TypedName(n, types) for n in names)))
        out.append("  )")
    out.append("  (:init")
    out.extend("    " + atom_text(a) for a in problem.init)
    out.extend(f"    (= {fluent_text(n.fluent)} {_num(n.value)})" for n in problem.numeric_init)
    for t in problem.timed_init:
        lit = atom_text(t.atom) if t.positive else f"(not {atom_text(t.atom)})"
        out.append(f"    (at {_num(t.time)} {lit})")
    out.append("  )")
    goal = problem.goal
    if problem.preferences or isinstance(goal, m.And) and goal.parts:
        parts = goal.parts if isinstance(goal, m.And) else (goal,)
        out.append("  (:goal (and")
        out.extend("    " + formula_text(p) for p in parts)
        out.extend("    " + preference_text(p) for p in problem.preferences)
        out.append("  ))")
    else:
        out.append(f"  (:goal {formula_text(goal)})")
    if problem.constraints:
        out.append("  (:constraints (and")
        out.extend("    " + constraint_text(c) for c in problem.constraints)
        out.append("  ))")
    if problem.metric is not None:
        out.append(f"  (:metric {problem.metric.sense} {num_text(problem.metric.expr)})")
    out.append(")")
    return "\n".join(out) + "\n"
