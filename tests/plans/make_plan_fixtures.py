"""Write the shared valid plans under tests/fixtures/plans/ (run by hand).

    /tmp/venv/bin/python tests/plans/make_plan_fixtures.py

For each benchmark domain, instances 1 and 2: a greedy best-first search
(goal-count heuristic) over the grounded task, with the state semantics of
planner.grounding.semantics; a durative action is applied as a whole (start
condition, start effect, end condition, end effect), and the sequence is then
scheduled one action after the other, each start = previous end + 0.01.
The plans are checked with VAL before they are written.
"""

from __future__ import annotations

import heapq
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))

from tests.conftest import instance, run_val  # noqa: E402

from planner.grounding import ground, semantics  # noqa: E402
from planner.grounding.semantics import State  # noqa: E402
from planner.pddl import load  # noqa: E402
from planner.plans import Plan, PlanStep, format_plan  # noqa: E402

DOMAINS = ["blocks", "gripper", "logistics", "satellite", "satellite-time-simple",
           "satellite-time", "satellite-numeric"]
OUT = HERE.parent / "fixtures" / "plans"


def durations(task, a, values):
    for dc in a.duration:
        return semantics.evaluate(dc.value, values)
    return 1.0


def successor(task, a, st):
    d = durations(task, a, st.values) if a.durative else float("nan")
    if not semantics.holds(a.start, st, d):
        return None
    s1 = semantics.apply(a.start_effect, st, d)
    if a.durative:
        if not semantics.holds(a.overall, s1, d) or not semantics.holds(a.end, s1, d):
            return None
        s1 = semantics.apply(a.end_effect, s1, d)
    return s1


def search(task, limit=2000000):
    def key(st):
        return (st.facts.tobytes(), np.round(st.values, 6).tobytes())

    def h(st):
        return min(semantics.unsatisfied(g, st).count() for g in task.goal)

    init = State(task.init.copy(), task.init_values.copy())
    frontier = [(h(init), 0, 0, init, ())]
    seen = {key(init)}
    n = 0
    while frontier and n < limit:
        _, _, _, st, path = heapq.heappop(frontier)
        if semantics.holds_any(task.goal, st):
            return path
        for i, a in enumerate(task.actions):
            s1 = successor(task, a, st)
            if s1 is None or key(s1) in seen:
                continue
            seen.add(key(s1))
            n += 1
            heapq.heappush(frontier, (h(s1), len(path) + 1, n, s1, path + (i,)))
    raise RuntimeError("no plan found")


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for dom in sys.argv[1:] or DOMAINS:
        for n in (1, 2):
            d, p = instance(dom, n)
            task = ground(*load(d, p))
            path = search(task)
            st = State(task.init.copy(), task.init_values.copy())
            steps, t = [], 0.0
            for i in path:
                a = task.actions[i]
                if task.durative:
                    dur = round(durations(task, a, st.values), 3)
                    steps.append(PlanStep(a.name, a.args, start=round(t, 3), duration=dur))
                    t += dur + 0.01
                else:
                    steps.append(PlanStep(a.name, a.args))
                st = successor(task, a, st)
            plan = Plan(tuple(steps), temporal=task.durative)
            text = format_plan(plan)
            verdict = run_val(d, p, text)
            print(dom, n, len(steps), "VAL valid" if verdict.valid else "VAL INVALID")
            assert verdict.valid, verdict.output
            (OUT / f"{dom}-{n}.plan").write_text(
                f"; {dom} instance {n}: a valid plan (found by tests/plans/make_plan_fixtures.py,"
                f" checked with VAL)\n" + text)


if __name__ == "__main__":
    main()
