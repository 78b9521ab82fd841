"""The child process of bench/bench_temporal.py for unified-planning's
examples: one example solved through the project's engine as a
unified-planning user calls it, in a fresh interpreter.

    python bench/engine_child.py REPORT.json EXAMPLE SEED TIMEOUT

``AnytimePlanner(name="genetic", params={"seed": SEED}).get_solutions(problem,
timeout=TIMEOUT)``: the first result with a plan gives the first-plan time
(the engine's search clock, metrics ``seconds``, and the wall time since
the call), the last result the final status and plan.  The problem and the
final plan are written as PDDL by unified-planning's own writer (the files
VAL then reads: the parent judges the plan, not this child).  Writes
REPORT.json atomically.
"""
import time

T0 = time.monotonic()

import json  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402


def _dump(path: str, data: dict) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(data, fh)
    os.replace(tmp, path)


def main() -> int:
    report, name, seed, timeout = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
    folder = Path(report).parent
    import unified_planning as up
    from unified_planning.engines import PlanGenerationResultStatus as Status
    from unified_planning.io import PDDLWriter
    from unified_planning.shortcuts import AnytimePlanner
    from unified_planning.test.examples import get_example_problems

    from planner.compare.engine import register

    up.environment.get_environment().credits_stream = None
    register()
    problem = get_example_problems()[name].problem
    rec: dict = {"example": name, "status": None, "first_plan_s": None,
                 "first_plan_wall_s": None, "plan": None, "message": ""}
    called = time.monotonic()
    last = None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # UP's credits and "ignored argument" notes
        with AnytimePlanner(name="genetic", params={"seed": seed}) as planner:
            for result in planner.get_solutions(problem, timeout=timeout):
                if result.plan is not None and rec["first_plan_s"] is None:
                    rec["first_plan_wall_s"] = round(time.monotonic() - called, 3)
                    secs = (result.metrics or {}).get("seconds")
                    rec["first_plan_s"] = float(secs) if secs else rec["first_plan_wall_s"]
                    _dump(report, {**rec, "partial": True})
                last = result
    rec["status"] = last.status.name if last is not None else "NO_RESULT"
    rec["message"] = "; ".join(m.message for m in (last.log_messages or ()))[:300] \
        if last is not None else ""
    if last is not None and last.plan is not None and last.status in (
            Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY):
        writer = PDDLWriter(problem)
        writer.write_domain(str(folder / "domain.pddl"))
        writer.write_problem(str(folder / "problem.pddl"))
        (folder / "plan.txt").write_text(writer.get_plan(last.plan))
        rec["plan"] = str(folder / "plan.txt")
    rec["wall_s"] = round(time.monotonic() - T0, 3)
    _dump(report, {**rec, "partial": False})
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    os._exit(code)   # skip interpreter teardown (the engine's daemon thread, numba)
