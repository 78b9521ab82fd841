"""The engine on unified-planning's own example problems (files nobody here
wrote): what ``supports()`` accepts, ``solve()`` answers with a plan UP's
validator accepts, or with a timeout; never UNSUPPORTED_PROBLEM or an error."""

from __future__ import annotations

import warnings

import pytest

up = pytest.importorskip("unified_planning")

from unified_planning.engines import PlanGenerationResultStatus as Status  # noqa: E402
from unified_planning.engines import ValidationResultStatus  # noqa: E402
from unified_planning.shortcuts import OneshotPlanner  # noqa: E402
from unified_planning.test.examples import get_example_problems  # noqa: E402

from planner.compare.engine import GeneticPlanner, register  # noqa: E402
from tests.compare.up_check import up_validates  # noqa: E402

EXAMPLES = get_example_problems()
ACCEPTED = sorted(n for n, e in EXAMPLES.items() if GeneticPlanner.supports(e.problem.kind))
#: short runs: a timeout is an allowed answer (matchcellar needs a required
#: concurrency the search's plans cannot express), an error is not
PARAMS = {"seed": 1, "population": 60, "generations": 150}
TIMEOUT = 5.0


@pytest.fixture(scope="module", autouse=True)
def _registered():
    up.environment.get_environment().credits_stream = None
    register()


def test_the_accepted_examples_include_timed_literals_and_refuse_timed_values():
    assert "basic_tils" in ACCEPTED          # timed literals with a durative action
    # a timed value of a numeric fluent: UP's writer names :timed-initial-effects,
    # which neither the search nor the validator runs
    assert "basic_numeric_with_timed_effect" not in ACCEPTED


@pytest.mark.xdist_group("pddl22-kernels")
@pytest.mark.parametrize("name", ACCEPTED)
def test_an_accepted_example_is_solved_validly_or_times_out(name):
    problem = EXAMPLES[name].problem
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # UP's credits and "no heuristic" notes
        with OneshotPlanner(name="genetic", params=PARAMS) as planner:
            result = planner.solve(problem, timeout=TIMEOUT)
    messages = [m.message for m in result.log_messages or ()]
    assert result.status in (Status.SOLVED_SATISFICING, Status.TIMEOUT), messages
    if result.status is Status.SOLVED_SATISFICING:
        assert up_validates(problem, result.plan) is ValidationResultStatus.VALID


def test_a_timed_numeric_value_forced_through_is_refused_with_the_reason():
    problem = EXAMPLES["basic_numeric_with_timed_effect"].problem
    with OneshotPlanner(name="genetic", params=PARAMS) as planner:
        planner.skip_checks = True
        result = planner.solve(problem, timeout=TIMEOUT)
    assert result.status is Status.UNSUPPORTED_PROBLEM
    assert "value := 1" in result.log_messages[0].message
    assert "sets a numeric fluent" in result.log_messages[0].message
