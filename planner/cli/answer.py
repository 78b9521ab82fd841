"""``planner solve``'s answer, one shape for both ways a run ends: the
search's outcome (:func:`from_outcome`) or the best plan already validated
when ``--time-limit`` comes first (:class:`planner.cli.wall.SolveRun`).

:func:`solve_json` is the one place the JSON answer's keys are made, so a
script reads the same keys whichever way the run ended; :func:`print_answer`
the one place the summary line is.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.cli.common import count_text, print_json


@dataclass(frozen=True)
class SolveAnswer:
    """What a run answers.  ``steps``: the answered plan's steps (also of an
    invalid best individual, whose count is reported); ``makespan`` and
    ``metric`` its validator's values, shown only when ``solved``;
    ``search_seconds``, ``polish_seconds`` and the polish's evaluations and
    budget None at the wall (the search did not end); ``objective`` None
    when unknown (the wall)."""

    solved: bool
    steps: tuple
    makespan: float | None
    energy: float | None
    cost: float | None
    metric: float | None
    generations: int
    evaluations: int
    search_seconds: float | None
    polish_seconds: float | None
    polish_evaluations: int | None
    polish_budget: int | None
    polish_limited: bool
    seed: int
    stop_reason: str
    stop_phrase: str
    objective: str | None
    durative: bool
    faults: tuple[str, ...]
    improvements: tuple


def from_outcome(outcome, durative: bool) -> SolveAnswer:
    """The answer of a search that ended (an ``api.SolveOutcome``)."""
    ev = outcome.evolution
    return SolveAnswer(
        solved=outcome.solved, steps=tuple(outcome.scheduled.steps),
        makespan=outcome.validation.makespan, energy=outcome.energy, cost=outcome.cost,
        metric=outcome.validation.metric, generations=ev.generations,
        evaluations=ev.evaluations, search_seconds=ev.search_seconds,
        polish_seconds=ev.polish_seconds, polish_evaluations=ev.polish_evaluations,
        polish_budget=ev.polish_budget, polish_limited=ev.polish_limited, seed=outcome.seed, stop_reason=ev.stop_reason,
        stop_phrase=ev.stop_phrase, objective=ev.objective, durative=durative,
        faults=() if outcome.solved else tuple(faults(outcome)),
        improvements=tuple(outcome.improvements))


def faults(outcome) -> list[str]:
    """The best individual's remaining faults, in words."""
    lines = [f"best individual: {outcome.validation.message}"]
    counts = {k: v for k, v in outcome.evolution.counts.items() if v}
    if counts:
        lines.append("fitness counts: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return lines


def _round(x: float | None) -> float | None:
    return None if x is None else round(x, 3)


def solve_json(a: SolveAnswer, seconds: float) -> dict:
    """The JSON answer.  ``seconds``: since the process started, the origin
    of every time in it (``first_plan_seconds``, the improvements',
    ``--time-limit``); ``search_seconds`` and ``polish_seconds`` are the
    spans of its parts."""
    return {
        "status": "solved" if a.solved else "unsolved",
        "valid": a.solved,
        "makespan": a.makespan if a.solved else None,
        "energy": a.energy,
        "cost": a.cost,
        "metric": a.metric if a.solved else None,
        "actions": len(a.steps),
        "agents_used": len({s.agent for s in a.steps if s.agent is not None}),
        "generations": a.generations,
        "evaluations": a.evaluations,
        "seconds": round(seconds, 3),
        "search_seconds": _round(a.search_seconds),
        "polish_seconds": _round(a.polish_seconds),
        "polish_evaluations": a.polish_evaluations,
        "polish_budget": a.polish_budget,
        "seed": a.seed,
        "stop_reason": a.stop_reason,
        "objective": a.objective,
        "durative": a.durative,
        "faults": list(a.faults),
        "first_plan_seconds": _round(a.improvements[0].seconds) if a.improvements else None,
        "improvements": [r.as_json() for r in a.improvements],
        "steps": [{"agent": s.agent, "action": s.label, "start": s.start,
                   "duration": s.duration} for s in a.steps] if a.solved else [],
    }


def print_answer(a: SolveAnswer, plan, *, json: bool, output: str | None,
                 seconds: float) -> None:
    """The answer: JSON, or the summary line and the plan (``plan``, unless
    written to ``output``), or the faults of an unsolved run; ``seconds``
    since the process started, as the anytime plans'."""
    if json:
        print_json(solve_json(a, seconds))
        return
    summary = (f"; {'solved' if a.solved else 'no valid plan found'}: {len(a.steps)} actions, "
               f"makespan {a.makespan:g}, cost {a.cost:.3f}, {a.generations} generations, "
               f"stopped: {a.stop_phrase}, {seconds:.2f} s, seed {a.seed}")
    if a.objective in ("energy", "weighted"):     # the energy of eq. 3, when minimised
        summary += f", energy {a.energy:g}"
    if a.polish_limited:
        summary += f", polish stopped at its budget of {count_text(a.polish_budget)} evaluations"
    if not a.solved:
        print(summary)
        for line in a.faults:
            print("; " + line)
        return
    if a.metric is not None:
        summary += f", metric {a.metric:g}"
    if output:
        print(summary + f"; plan written to {output}")
        return
    # (at the wall too: a plan was reported, so the plans layer was imported long ago)
    from planner.plans.planfile import format_plan

    print(summary)
    print(format_plan(plan), end="")
