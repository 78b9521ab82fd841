"""What the page's buttons do, as functions from the editors' texts to
JSON-ready dicts: check, ground, validate/explain, chart.

They parse the texts given (no file is read or written: a page's input
never reaches the server's file system) with the file names the editors
carry, so that a :class:`~planner.errors.PlannerError` is positioned as the
command line positions it (``domain.pddl:7:19: ...``) and the page can mark
the line.  Each runs in a worker process (:mod:`planner.serve.workers`),
under its limits; the solve is :func:`planner.serve.solving.run_solve`.
"""

from __future__ import annotations

import io
from typing import Any

from planner import api
from planner.errors import PlannerError, PlannerWarning, SourceSpan
from planner.grounding import GroundingLimits

#: the file name each editor's text is parsed under (what positions name)
DOMAIN_FILE, PROBLEM_FILE, PLAN_FILE = "domain.pddl", "problem.pddl", "plan.txt"
#: a grounding larger than this is refused with a positioned error, not built
MAX_ACTIONS = 200_000


def span_json(span: SourceSpan | None, texts: dict[str, str]) -> dict[str, Any] | None:
    """A span as the page needs it: which editor, line, column, end, and the
    source line (from the submitted text, never from a file)."""
    if span is None:
        return None
    lines = texts.get(span.file, "").splitlines()
    source = lines[span.line - 1] if 1 <= span.line <= len(lines) else None
    return {"file": span.file, "line": span.line, "column": span.column,
            "end_line": span.end_line, "end_column": span.end_column, "source": source}


def error_json(err: PlannerError, texts: dict[str, str]) -> dict[str, Any]:
    """A PlannerError as the CLI prints it (``str(err)``: file:line:col:
    message (breadcrumbs)) plus its parts, for the editor's marks."""
    return {"text": str(err), "message": err.message, "kind": type(err).__name__,
            "context": list(err.context), "hint": err.hint, "span": span_json(err.span, texts)}


def warning_json(w: PlannerWarning, texts: dict[str, str]) -> dict[str, Any]:
    return {"text": str(w), "message": w.message, "note": w.note,
            "context": list(w.context), "span": span_json(w.span, texts)}


def texts_of(domain: str, problem: str, plan: str | None = None) -> dict[str, str]:
    """The editors' texts keyed by the file names their positions carry."""
    out = {DOMAIN_FILE: domain, PROBLEM_FILE: problem}
    if plan is not None:
        out[PLAN_FILE] = plan
    return out


def load_texts(domain: str, problem: str, max_actions: int = MAX_ACTIONS) -> api.Loaded:
    """Parse, check and ground the two texts (as :func:`planner.api.load`
    does files)."""
    from planner.pddl import parse_domain, parse_problem

    d = parse_domain(domain, DOMAIN_FILE)
    p = parse_problem(problem, PROBLEM_FILE, domain=d)
    return api.load_models(d, p, GroundingLimits(max_actions=max_actions))


def check(domain: str, problem: str) -> dict[str, Any]:
    """Parse and check both texts: ``ok`` and the warnings (notes too, as
    ``planner ground`` shows them), or raise the first error."""
    texts = texts_of(domain, problem)
    loaded = load_texts(domain, problem)
    return {"ok": True, "warnings": [warning_json(w, texts) for w in loaded.warnings],
            "unsolvable": loaded.unsolvable,
            "summary": f"domain {loaded.task.domain_name}, problem {loaded.task.problem_name}: "
                       f"no errors, {sum(not w.note for w in loaded.warnings)} warning(s)"}


def ground(domain: str, problem: str) -> dict[str, Any]:
    """What ``planner ground --list --json`` prints, with the warnings."""
    from planner.cli.ground import ground_counts

    texts = texts_of(domain, problem)
    loaded = load_texts(domain, problem)
    task = loaded.task
    counts = ground_counts(task)
    counts["object_names"] = list(task.objects)
    counts["grounded_actions"] = sorted({a.label for a in task.actions})
    counts["fact_names"] = [task.fact_name(i) for i in range(task.num_facts)]
    counts["fluent_names"] = [task.fluent_name(i) for i in range(task.num_fluents)]
    return {"ok": True, "ground": counts,
            "warnings": [warning_json(w, texts) for w in loaded.warnings]}


def _step_line(plan, step: int) -> int | None:
    """The plan editor's line of step ``step`` (the page marks it)."""
    if 0 <= step < len(plan.steps) and plan.steps[step].span is not None:
        return plan.steps[step].span.line
    return None


def explain(domain: str, problem: str, plan_text: str) -> dict[str, Any]:
    """Validate the plan and give its trace step by step: for every entry
    what it needs (held or not), adds, deletes and the state after it, the
    facts it changed marked; plus the verdict and ``planner explain``'s text."""
    from planner.plans.explain import explain as explain_text
    from planner.plans.explain import to_json
    from planner.plans.planfile import parse_plan

    loaded = load_texts(domain, problem)
    task = loaded.task
    plan = parse_plan(plan_text, PLAN_FILE)
    result = loaded.validate(plan)
    name = task.fact_name
    before = {i for i in range(task.num_facts) if task.init[i]}
    steps = []
    for e in result.trace:
        needs = [{"fact": name(i), "holds": i not in e.missing} for i in e.required]
        needs += [{"fact": f"(not {name(i)})", "holds": i not in e.present} for i in e.forbidden]
        failed = {t.split(" (with ")[0] for t in e.numeric_failed}
        needs += [{"fact": t, "holds": t not in failed} for t in e.numeric_required]
        entry: dict[str, Any] = {
            "label": e.label, "part": e.part, "time": e.time, "happening": e.happening + 1,
            "step": None if e.part == "timed" else e.step + 1,
            "line": None if e.part == "timed" else _step_line(plan, e.step),
            "needs": needs, "satisfied": e.satisfied, "numeric_failed": list(e.numeric_failed),
            "adds": [name(i) for i in e.added], "deletes": [name(i) for i in e.deleted],
            "sets": [f"{task.fluent_name(c.fluent)}: {c.before:g} -> {c.after:g}"
                     for c in e.numeric],
            "state": None, "changed": []}
        if e.state_after is not None and e.part != "overall":
            after = set(e.state_after)
            entry["state"] = [name(i) for i in sorted(after)]
            entry["changed"] = [name(i) for i in sorted(after - before)]
            entry["removed"] = [name(i) for i in sorted(before - after)]
            before = after
        steps.append(entry)
    verdict = to_json(result)
    verdict["line"] = None if result.step is None else _step_line(plan, result.step)
    return {"ok": True, "verdict": verdict, "steps": steps,
            "initial": [name(i) for i in range(task.num_facts) if task.init[i]],
            "goal_missing": [name(i) for i in result.goal_missing],
            "temporal": plan.temporal,
            "text": explain_text(task, plan, result),
            "warnings": [warning_json(w, texts_of(domain, problem, plan_text))
                         for w in loaded.warnings if not w.note]}


def chart(domain: str, problem: str, plan_text: str, fmt: str = "svg") -> bytes:
    """The Gantt chart of the plan (``planner gantt``'s rows and drawing),
    as SVG or PNG bytes, drawn in memory."""
    from planner.plans.planfile import parse_plan
    from planner.report.gantt import chart_rows, figure

    if fmt not in ("svg", "png"):
        raise PlannerError(f"unknown chart format '{fmt}'", hint="svg or png")
    loaded = load_texts(domain, problem)
    plan = parse_plan(plan_text, PLAN_FILE)
    fig = figure(chart_rows(loaded.task, plan), title=loaded.task.problem_name)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, bbox_inches="tight")   # a bare Figure: no pyplot state
    return buf.getvalue()
