"""The seeded runs that pin the GA's results (the regression net).

``python -m tests.ga.regression_cases`` re-runs every case and rewrites
``regression_pins.json``.  Do that only in a commit that means to change the
search's results and says why; a restructuring keeps every pin.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PINS = Path(__file__).with_name("regression_pins.json")
CASE_STUDY = ("domains/underwater.pddl", "problems/underwater/case-study.pddl")


def cases(benchmarks: Path) -> list[tuple[str, Path, Path, dict, int]]:
    """(id, domain, problem, GAConfig fields, seed) of every pinned run."""
    out = []
    d, p = (ROOT / f for f in CASE_STUDY)
    out += [(f"case-study-s{s}", d, p, {"population": 100}, s) for s in range(10)]
    for name, numbers in (("satellite-time-simple", range(1, 6)), ("logistics", range(1, 4)),
                          ("satellite-numeric", range(1, 3))):
        for n in numbers:
            out.append((f"{name}-{n}", benchmarks / name / "domain.pddl",
                        benchmarks / name / "instances" / f"instance-{n}.pddl", {}, 1))
    for n in (1, 2):
        out.append((f"briefcase-p0{n}", ROOT / "domains/briefcase.pddl",
                    ROOT / f"problems/briefcase/p0{n}.pddl", {}, 1))
    return out


def run(domain: Path, problem: Path, fields: dict, seed: int) -> dict:
    """What a pin records of one ``planner solve`` run."""
    from planner import api
    from planner.ga import GAConfig
    from planner.plans.planfile import format_plan

    outcome = api.solve(api.load(domain, problem), GAConfig(**fields), seed=seed)
    ev, plan = outcome.evolution, outcome.scheduled
    return {"solved": outcome.solved, "makespan": outcome.validation.makespan,
            "cost": ev.cost, "actions": len(plan.steps), "generations": ev.generations,
            "plan_sha1": hashlib.sha1(format_plan(plan).encode()).hexdigest()}


if __name__ == "__main__":
    from tests.conftest import BENCHMARKS

    pins = {}
    for key, d, p, fields, seed in cases(BENCHMARKS):
        pins[key] = run(d, p, fields, seed)
        print(key, pins[key], flush=True)
    PINS.write_text(json.dumps(pins, indent=1, sort_keys=True) + "\n")
