"""How the validator's messages name things: numbers and times, plan
steps, facts, failed conditions and the interference of two events.

One place for the words, so every message of :mod:`planner.plans.validate`
names a step (``Step 3, (a b) at time 1.500``) and a condition the same way.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from planner.grounding import semantics
from planner.grounding.interference import Interference, Part
from planner.grounding.semantics import State
from planner.grounding.task import DURATION, Condition, GroundTask, LinearExpr, NumericCondition
from planner.plans.plan import PlanStep


def fmt_num(x: float) -> str:
    if x != x:
        return "undefined"
    if float(x).is_integer():
        return str(int(x))
    return f"{x:.6g}"


def fmt_time(t: float) -> str:
    return f"{t:.3f}"


def step_words(k: int, label: str, time: float | None = None, *, first: bool = True) -> str:
    """How every message names plan step ``k`` (0-based): 'Step 3, (a b)',
    with ' at time 1.500' when it is timed; 'step ...' inside a sentence."""
    word = "Step" if first else "step"
    return f"{word} {k + 1}, {label}" + ("" if time is None else f" at time {fmt_time(time)}")


def fluents_of(expr: LinearExpr) -> list[int]:
    return [int(i) for i in expr.index.tolist() if i >= 0]


def describe_numeric(task: GroundTask, cond: NumericCondition, values: np.ndarray,
                     duration: float = float("nan")) -> str:
    text = cond.text or f"expression {cond.op} 0"
    parts = []
    for i in dict.fromkeys(fluents_of(cond.expr)):
        parts.append(f"{task.fluent_name(i)} = {fmt_num(values[i])}")
    if DURATION in cond.expr.index.tolist() and duration == duration:
        parts.append(f"?duration = {fmt_num(duration)}")
    return text + (f" (with {', '.join(parts)})" if parts else "")


def fact_list(task: GroundTask, facts: tuple[int, ...]) -> str:
    return ", ".join(task.fact_name(i) for i in facts)


def why_false(task: GroundTask, cond: Condition, state: State, duration: float) -> tuple[
        semantics.Unsatisfied, list[str]]:
    """The failing parts of a condition and their descriptions."""
    un = semantics.unsatisfied(cond, state, duration)
    words = []
    if un.missing:
        words.append(("the fact " if len(un.missing) == 1 else "the facts ")
                     + fact_list(task, un.missing) + (" is false" if len(un.missing) == 1 else " are false"))
    if un.present:
        words.append(("the fact " if len(un.present) == 1 else "the facts ")
                     + fact_list(task, un.present)
                     + (" is true but must be false" if len(un.present) == 1
                        else " are true but must be false"))
    for c in un.numeric:
        words.append("the condition " + describe_numeric(task, c, state.values, duration)
                     + " does not hold")
    return un, words


def sentence(words: list[str]) -> str:
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " and " + words[-1]


_INTERFERENCE = {"adds-tested": "adds {items}, which {other} tests",
                 "deletes-tested": "deletes {items}, which {other} tests",
                 "adds-deleted": "adds {items}, which {other} deletes",
                 "changes-read": "changes {items}, which {other} reads"}


def interference_words(task: GroundTask, why: Interference) -> str:
    """An :class:`Interference` of two events in words ('the first ...')."""
    if why.kind == "assigns":
        return f"both change {task.fluent_name(why.items[0])} and one of them assigns or scales it"
    names = (", ".join(task.fluent_name(i) for i in why.items) if why.kind == "changes-read"
             else fact_list(task, why.items))
    first, other = ("the first", "the second") if why.first == 0 else ("the second", "the first")
    return f"{first} " + _INTERFERENCE[why.kind].format(items=names, other=other)


def unknown_message(task: GroundTask, step: PlanStep, index: int, time: float | None,
                    diagnose: Callable[[str, tuple[str, ...]], str] | None) -> str:
    base = f"{step_words(index, step.label, time)}, is not an action of this problem"
    if diagnose is not None:
        try:
            why = diagnose(step.name, step.args)
        except Exception:  # the diagnosis is a courtesy; never let it hide the verdict
            why = ""
        if why:
            return f"{base}: {why.rstrip('.')}."
    if step.name not in task.schemas:
        return f"{base}: the domain has no action named '{step.name}'."
    params = task.schema_parameters[task.schemas.index(step.name)]
    if len(params) != len(step.args):
        return (f"{base}: '{step.name}' takes {len(params)} argument(s) "
                f"({' '.join(v for v, _ in params)}), the plan gives {len(step.args)}.")
    known = {name for name, _ in task.objects}
    unknown = [a for a in step.args if a not in known]
    if unknown:
        return f"{base}: the problem has no object named {', '.join(map(repr, unknown))}."
    return (f"{base}: with these arguments it can never apply (its static "
            "preconditions are false, or the arguments have the wrong types).")


def part_word(part: Part) -> str:
    return {"start": "start", "end": "end", "instant": "action", "overall": "invariant"}[part]

