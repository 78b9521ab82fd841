"""A step-by-step account of a plan's execution, for teaching STRIPS.

STRIPS semantics in one picture: a state is the set of true facts; a step
applies when its precondition facts are in the state; the next state is
``(state - deleted) | added``; the plan solves the task when the goal facts
are in the last state.  :func:`explain` prints exactly that, step by step,
from the trace :func:`~planner.plans.validate.validate` records::

    step 0: (pick-up b)
      needs    (clear b) ok, (ontable b) ok, (handempty) ok
      adds     (holding b)
      deletes  (clear b), (ontable b), (handempty)
      state    (clear a) (clear c) (holding b) (ontable a) (ontable c)

At the first fault it shows the failing condition where it failed, and then
the goal check.  PDDL 2.2: a timed initial literal shows as a happening of
its own (``t=34.000 timed literal: (at 34 (blocked s1))``); a derived fact
that a condition misses (or must not have) is explained by its rules: the
rule that makes it true, or per rule the facts that keep it false.  The text is deterministic (facts in index order, which the
grounder sorts), so it can be compared in tests and diffed by students.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from planner.grounding import semantics
from planner.grounding.derived import support
from planner.grounding.semantics import State
from planner.grounding.preferences import final_violations
from planner.grounding.task import VIOLATED, GroundTask
from planner.plans.plan import Plan
from planner.plans.validate import FailureReason, TraceEntry, ValidationResult, validate

_WIDTH = 100  # wrap long fact lists at about this many characters


def _num(x: float) -> str:
    if x != x:
        return "undefined"
    return str(int(x)) if float(x).is_integer() else f"{x:.6g}"


def _wrap(label: str, items: list[str], indent: str = "  ") -> list[str]:
    """``label item item ...`` wrapped at _WIDTH, continuation lines aligned."""
    head = f"{indent}{label:<9}"
    if not items:
        return [head + "-"]
    out, line = [], head
    for it in items:
        if len(line) + len(it) + 1 > _WIDTH and line.strip() != label:
            out.append(line.rstrip())
            line = " " * len(head)
        line += it + " "
    out.append(line.rstrip())
    return out


def _rule_text(task: GroundTask, rule) -> str:
    assert task.derived is not None
    return f"the rule for {task.fact_name(rule.head)} at {task.derived.sources[rule.source]}"


def _derived_lines(task: GroundTask, facts: np.ndarray | None, fact: int) -> list[str]:
    """Why derived ``fact`` has its value in the state ``facts`` (bool[F])."""
    if task.derived is None or facts is None or not task.derived.derived[fact]:
        return []
    state = State(facts, task.init_values)
    rule, failing = support(task.derived, state, fact)
    name = task.fact_name(fact)
    if rule is not None:
        body = [task.fact_name(i) for i in rule.body.pos.tolist()] + \
            [f"(not {task.fact_name(i)})" for i in rule.body.neg.tolist()]
        return _wrap("derived", [f"{name} is true by {_rule_text(task, rule)}:"] + body)
    if not failing:
        return [f"  derived  {name} is false: no rule for it can ever hold"]
    out = []
    for r, un in failing[:3]:
        why = [task.fact_name(i) for i in un.missing] + \
            [f"(not {task.fact_name(i)})" for i in un.present] + [c.text for c in un.numeric]
        out += _wrap("derived", [f"{name} is false: {_rule_text(task, r)} misses"] + why)
    if len(failing) > 3:
        out.append(f"  derived  ... and {len(failing) - 3} more rule(s) for {name}, none holds")
    return out


def _entry_lines(task: GroundTask, e: TraceEntry, before: np.ndarray | None = None
                 ) -> list[str]:
    if e.part == "timed":
        lines = [f"t={e.time:.3f} timed literal: {e.label}"]
        lines += _wrap("adds", [task.fact_name(i) for i in e.added])
        lines += _wrap("deletes", [task.fact_name(i) for i in e.deleted])
        return lines
    # steps count from 1 in what people read, as the lines of the plan file do
    where = f"step {e.step + 1}" if e.time is None else f"t={e.time:.3f} step {e.step + 1}"
    part = {"instant": "", "start": " start", "end": " end", "overall": " (over all)"}[e.part]
    lines = [f"{where}: {e.label}{part}"]
    missing, present = set(e.missing), set(e.present)
    needs = [f"{task.fact_name(i)} {'MISSING' if i in missing else 'ok'}" for i in e.required]
    needs += [f"(not {task.fact_name(i)}) {'VIOLATED' if i in present else 'ok'}"
              for i in e.forbidden]
    failed_text = {t.split(" (with ")[0] for t in e.numeric_failed}
    needs += [f"{t} {'FAILS' if t in failed_text else 'ok'}" for t in e.numeric_required]
    label = {"overall": "keeps", "end": "needs"}.get(e.part, "needs")
    lines += _wrap(label, [n + "," for n in needs[:-1]] + needs[-1:])
    for i in e.missing + e.present:
        lines += _derived_lines(task, before, i)
    if not e.satisfied:
        for t in e.numeric_failed:
            lines.append(f"  because  {t}")
        return lines
    if e.part == "overall":
        return lines
    if e.state_after is None:
        lines.append("  (not applied: another event of this happening failed)")
        return lines
    lines += _wrap("adds", [task.fact_name(i) for i in e.added])
    lines += _wrap("deletes", [task.fact_name(i) for i in e.deleted])
    for c in e.numeric:
        fn, args = task.fluents[c.fluent]
        if fn == VIOLATED:   # a precondition preference false when the step applied
            lines.append(f"  prefers  preference {args[0]} VIOLATED (its condition is false "
                         f"here): {task.fluent_name(c.fluent)} {_num(c.before)} -> "
                         f"{_num(c.after)}")
            continue
        lines.append(f"  sets     {task.fluent_name(c.fluent)}: {_num(c.before)} -> {_num(c.after)}")
    return lines


def _preference_lines(task: GroundTask, result: ValidationResult) -> list[str]:
    """Which preferences the plan violates: the goal preference instances
    false at the end, the steps that applied with a precondition preference
    false, those whose ``over all`` preference failed (and how many times),
    and the count per name (what ``is-violated`` gives the metric)."""
    if task.preferences is None or result.final_state is None:
        return []
    out = ["", "preferences:"]
    false_at_end = final_violations(task, result.final_state.facts, result.final_state.values)
    for g in false_at_end:
        name = g.name or "(anonymous)"
        out += _wrap("goal", [f"preference {name} {g.text} VIOLATED at the end"])
    held = len(task.preferences.goal) - len(false_at_end)
    if task.preferences.goal:
        out.append(f"  goal     {held} of {len(task.preferences.goal)} goal preference "
                   "instance(s) hold at the end")
    steps: dict[str, list[str]] = {}
    for e in result.trace:
        for c in e.numeric:
            fn, args = task.fluents[c.fluent]
            if fn == VIOLATED:
                where = f"step {e.step + 1}" + ("" if e.time is None else f" (t={e.time:.3f})")
                steps.setdefault(args[0], []).append(where)
    for name, where in steps.items():
        out += _wrap("step", [f"preference {name} VIOLATED at"] +
                     [w + "," for w in where[:-1]] + where[-1:])
    for words in result.during_violated:    # over all: once per happening inside
        out += _wrap("over all", [f"VIOLATED at {words}"])
    counts = ", ".join(f"{n} x{c}" for n, c in result.violated) or "none"
    out.append(f"  count    violated: {counts}")
    return out


def explain(task: GroundTask, plan: Plan, result: ValidationResult | None = None) -> str:
    """The execution of ``plan`` in plain text, step by step (or happening by
    happening), then the verdict and the goal check.

    Parameters
    ----------
    task, plan:
        What was validated.
    result:
        The validation result; computed with default settings when None.
    """
    if result is None:
        result = validate(task, plan)
    out = [f"Plan for {task.problem_name} (domain {task.domain_name}): "
           f"{len(plan)} step(s), {'temporal' if plan.temporal else 'sequential'}"]
    init = tuple(i for i in range(task.num_facts) if task.init[i])
    out += _wrap("initial", [task.fact_name(i) for i in init], indent="")
    if task.num_fluents:
        vals = [f"{task.fluent_name(i)}={_num(task.init_values[i])}" for i in range(task.num_fluents)]
        out += _wrap("values", vals, indent="")
    out.append("")
    entries = result.trace
    before = task.init.copy()   # the state before the current happening
    i = 0
    while i < len(entries):
        e = entries[i]
        # all entries of one happening share the state after it
        j = i
        while j + 1 < len(entries) and entries[j + 1].happening == e.happening \
                and entries[j + 1].part != "overall" and e.part != "overall":
            j += 1
        if plan.temporal and (i == 0 or entries[i - 1].happening != e.happening):
            out.append(f"happening {e.happening + 1} at time {e.time:.3f}")
        after = next((x.state_after for x in entries[i:j + 1] if x.state_after is not None),
                     None)
        for k in range(i, j + 1):
            # an over-all check reads the state after its happening
            seen = _facts(task, after) if entries[k].part == "overall" and after is not None \
                else before
            out += _entry_lines(task, entries[k], seen)
        last = entries[j]
        if last.state_after is not None and last.part != "overall":
            out += _wrap("state", [task.fact_name(f) for f in last.state_after])
            before = _facts(task, last.state_after)
        out.append("")
        i = j + 1
    if result.valid:
        out.append("RESULT   valid. " + result.message)
    else:
        out.append(f"RESULT   invalid ({result.reason.value}). " + result.message)
    if result.reason in (FailureReason.NONE, FailureReason.GOAL) and result.final_state is not None:
        out.append("")
        out.append("goal check:")
        state = result.final_state
        for alt in task.goal[:1] if len(task.goal) == 1 else task.goal:
            un = semantics.unsatisfied(alt, state)
            items = [f"{task.fact_name(i)} {'MISSING' if i in un.missing else 'ok'}"
                     for i in alt.pos.tolist()]
            items += [f"(not {task.fact_name(i)}) {'VIOLATED' if i in un.present else 'ok'}"
                      for i in alt.neg.tolist()]
            items += [f"{c.text} {'FAILS' if c in un.numeric else 'ok'}" for c in alt.numeric]
            out += _wrap("goal", [s + "," for s in items[:-1]] + items[-1:])
            for i in un.missing + un.present:
                out += _derived_lines(task, state.facts, i)
    if result.reason in (FailureReason.NONE, FailureReason.GOAL, FailureReason.CONSTRAINT):
        out += _constraint_lines(task, result)
    if result.reason in (FailureReason.NONE, FailureReason.GOAL):
        out += _preference_lines(task, result)
    if result.metric is not None and task.metric is not None:
        out.append(f"metric   {task.metric.sense} {task.metric.text or 'metric'} = "
                   f"{_num(result.metric)}")
    if result.valid:   # an invalid plan has no makespan: it does not run to its end
        out.append(f"makespan {_num(result.makespan)}")
    return "\n".join(out) + "\n"


def _constraint_lines(task: GroundTask, result: ValidationResult) -> list[str]:
    """The PDDL 3 trajectory constraints checked on a plan that ran to its
    end: each broken one with when it broke (hard ones and preferences)."""
    if not task.constraints:
        return []
    hard = sum(c.preference is None for c in task.constraints)
    out = ["", f"constraints: {len(task.constraints)} checked ({hard} hard), "
               f"{len(result.constraints_broken)} broken"]
    out += [f"  broken   {w}" for w in result.constraints_broken]
    return out


def _facts(task: GroundTask, true: tuple[int, ...]) -> np.ndarray:
    facts = np.zeros(task.num_facts, dtype=bool)
    facts[list(true)] = True
    return facts


def to_json(result: ValidationResult) -> dict[str, Any]:
    """The verdict as a JSON-ready dict (for ``--json`` output): ``step`` is
    the failing step counted from 1, as in the message; ``makespan`` is None
    for an invalid plan (a plan that does not run has none)."""
    return {
        "valid": result.valid,
        "reason": result.reason.name,
        "step": None if result.step is None else result.step + 1,
        "time": result.time,
        "message": result.message,
        "metric": result.metric,
        "makespan": result.makespan if result.valid else None,
        "violated": dict(result.violated),
    }
