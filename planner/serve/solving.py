"""The playground's Solve: :func:`planner.api.solve` with its progress sent
to the page as it happens.

``emit`` gets small JSON-ready dicts: ``progress`` (generation, best cost,
feasible) at most :data:`PROGRESS_EVERY` seconds apart, since the page
cannot read faster than that and each message crosses two processes;
``plan`` for each valid plan found (the first one is what a student waits
for); the caller sends the final answer, the dict returned.
"""

from __future__ import annotations

import time
from typing import Any, Callable

from planner import api
from planner.serve.actions import DOMAIN_FILE, PROBLEM_FILE, load_texts, texts_of, warning_json

#: seconds between two progress messages
PROGRESS_EVERY = 0.25


def run_solve(domain: str, problem: str, *, time_limit: float, seed: int,
              emit: Callable[[dict[str, Any]], None],
              should_stop: Callable[[], bool]) -> dict[str, Any]:
    """Solve the two texts within ``time_limit`` seconds (the search stops
    early when ``should_stop`` says so, keeping its best plan); the answer:
    the plan's text, the validator's verdict, the search's figures."""
    from planner.ga import GAConfig
    from planner.plans.explain import to_json
    from planner.plans.planfile import format_plan

    started = time.monotonic()
    loaded = load_texts(domain, problem)
    warnings = [warning_json(w, texts_of(domain, problem)) for w in loaded.warnings if not w.note]
    if loaded.unsolvable:
        return {"ok": True, "solved": False, "plan": None, "message": loaded.unsolvable,
                "warnings": warnings, "verdict": None}
    last = [0.0]

    def on_generation(generation: int, stats) -> None:
        now = time.monotonic()
        if now - last[0] >= PROGRESS_EVERY:
            last[0] = now
            emit({"type": "progress", "generation": int(generation),
                  "best": float(stats.best_so_far), "feasible": bool(stats.best_feasible),
                  "phase": str(stats.phase), "seconds": round(now - started, 3)})

    def on_plan(improvement) -> None:
        emit({"type": "plan", "seconds": round(improvement.seconds, 3),
              "generation": int(improvement.generation), "cost": float(improvement.cost),
              "makespan": float(improvement.makespan), "steps": len(improvement.plan),
              "plan": format_plan(improvement.plan)})

    outcome = api.solve(loaded, GAConfig(), seed=seed, callback=on_generation,
                        should_stop=should_stop, on_plan=on_plan,
                        deadline=started + time_limit, started=started)
    plan = outcome.plan
    evo = outcome.evolution
    return {"ok": True, "solved": outcome.solved,
            "plan": None if plan is None else format_plan(plan),
            "temporal": bool(loaded.task.durative),
            "verdict": to_json(outcome.validation),
            "message": outcome.validation.message,
            "cost": float(outcome.cost), "generations": int(evo.generations),
            "stop_reason": str(getattr(evo.stop_reason, "value", evo.stop_reason)),
            "seconds": round(time.monotonic() - started, 3),
            "first_plan_seconds": outcome.first_plan_seconds,
            "files": [DOMAIN_FILE, PROBLEM_FILE], "warnings": warnings}
