"""Tasks with nothing of one kind (issue 21): no facts, no fluents, no goal
atom, no action.  unified-planning's ``counters`` (numeric fluents only, no
predicate) crashed the final polish after a valid plan was found; a task
grounding to no action crashed the Pareto search.  Every path a user takes
is run on each: ``solve``, ``solve --objective pareto``, ``replan`` (with an
event that makes it search) and the unified-planning engine's ``solve``;
each plan is checked by VAL."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pytest

from planner.cli import main
from tests.cli.shell import planner
from tests.conftest import ROOT, run_val

up = pytest.importorskip("unified_planning")

ZEROES = ROOT / "tests" / "fixtures" / "zeroes"
COUNTERS = Path(up.__file__).parent / "test" / "pddl" / "counters"

#: name: (domain, problem, what the task lacks, an event that changes the state at T=1)
CASES = {
    "counters": (COUNTERS / "domain.pddl", COUNTERS / "problem.pddl", "facts, goal atoms",
                 "(:event (= (value c3) 0))"),
    "tanks": (ZEROES / "tanks-domain.pddl", ZEROES / "tanks-p01.pddl",
              "facts, goal atoms (durative)", "(:event (= (level a) 0))"),
    "chores": (ZEROES / "chores-domain.pddl", ZEROES / "chores-p01.pddl", "fluents",
               "(:event (not (clean kitchen)) (at bob hall) (not (at bob kitchen)))"),
    "empty-goal": (ZEROES / "chores-domain.pddl", ZEROES / "chores-p02-empty-goal.pddl",
                   "goal atoms, fluents", None),
    "no-action": (ZEROES / "chores-domain.pddl", ZEROES / "chores-p03-no-person.pddl",
                  "actions, fluents", None),
    "bare": (ZEROES / "bare-domain.pddl", ZEROES / "bare-p01.pddl",
             "facts, fluents, goal atoms", None),
}
SMALL = ("--generations", "60", "--seed", "1")


def _run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def solved(tmp_path_factory) -> dict[str, Path]:
    """``planner solve -o`` on each case, as a user runs it (a process of its own)."""
    d = tmp_path_factory.mktemp("zeroes")
    plans = {}
    for name, (domain, problem, _, _) in CASES.items():
        path = d / f"{name}.plan"
        proc = planner("solve", str(domain), str(problem), "-o", str(path), "--quiet", *SMALL)
        assert proc.returncode == 0 and "Traceback" not in proc.stderr, (name, proc.stderr)
        assert "; solved:" in proc.stdout, (name, proc.stdout)
        plans[name] = path
    return plans


@pytest.mark.parametrize("name", CASES)
def test_solve_writes_a_plan_val_accepts(solved, name):
    domain, problem, _, _ = CASES[name]
    text = solved[name].read_text()
    assert run_val(domain, problem, text).valid, (name, text)
    if name == "counters":
        assert len([ln for ln in text.splitlines() if ln.strip()]) >= 6


@pytest.mark.parametrize("name", CASES)
def test_pareto_front_has_valid_plans(tmp_path, name):
    domain, problem, _, _ = CASES[name]
    code, out, err = _run("solve", str(domain), str(problem), "--objective", "pareto", "--json",
                          "-o", str(tmp_path / "P"), "--quiet", *SMALL)
    assert code == 0, (name, out, err)
    data = json.loads(out)
    assert data["status"] == "solved" and data["front"], data
    for row in data["front"]:
        assert run_val(domain, problem, Path(row["file"]).read_text()).valid


@pytest.mark.parametrize("name", CASES)
def test_replan_answers_with_a_valid_plan(solved, tmp_path, name):
    domain, problem, _, event = CASES[name]
    argv = ["replan", str(domain), str(problem), str(solved[name]), "--at", "1",
            "-o", str(tmp_path / "new.plan"), "--state-out", str(tmp_path / "state.pddl"),
            "--generations", "60"]
    if event is not None:
        (tmp_path / "event.pddl").write_text(event + "\n")
        argv += ["--event", str(tmp_path / "event.pddl")]
    code, out, err = _run(*argv)
    assert code == 0, (name, out, err)
    assert run_val(domain, tmp_path / "state.pddl", (tmp_path / "new.plan").read_text()).valid


def test_a_task_without_action_whose_goal_fails_is_unsolvable():
    domain = ZEROES / "chores-domain.pddl"
    problem = ZEROES / "chores-p04-no-person-unsolvable.pddl"
    for extra in ((), ("--objective", "pareto")):
        code, out, err = _run("solve", str(domain), str(problem), "--json", "--quiet", *extra)
        assert code == 1 and json.loads(out)["status"] == "unsolvable", (out, err)


@pytest.mark.parametrize("name", CASES)
def test_engine_solves_what_up_reads(name):
    from unified_planning.engines import PlanGenerationResultStatus as Status
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import PlanValidator

    from planner.compare.engine import GeneticPlanner

    domain, problem, _, _ = CASES[name]
    prob = PDDLReader().parse_problem(str(domain), str(problem))
    engine = GeneticPlanner(seed=1, generations=60)
    assert engine.supports(prob.kind)
    result = engine.solve(prob)
    assert result.status == Status.SOLVED_SATISFICING, result
    with PlanValidator(problem_kind=prob.kind, plan_kind=result.plan.kind) as v:
        assert v.validate(prob, result.plan).status == ValidationResultStatus.VALID
