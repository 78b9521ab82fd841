"""The rovers-like generator (issue 24): deterministic, solvable (its
witness plan is one VAL and our validator accept, recharges and all), and a
small problem of it solved by the planner, VAL-valid."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planner import api
from planner.experiments import rovers as rv
from planner.ga import GAConfig
from planner.plans.planfile import format_plan, parse_plan

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = ROOT / "domains" / "rovers-like.pddl"
COUNTS = ("rovers", "waypoints", "cameras", "objectives")


def _problem(n: int, seed: int) -> rv.Rovers:
    return rv.random_rovers(**dict(zip(COUNTS, rv.IPC_LIKE[n - 1])),
                            rng=np.random.default_rng(seed), seed=seed)


def test_same_seed_same_problem_other_seed_other_problem():
    text = [rv.rovers_pddl(_problem(5, s)) for s in (3, 3, 4)]
    assert text[0] == text[1]
    assert text[0] != text[2]


#: their witnesses recharge 4, 0, 19 and 19 times
@pytest.mark.parametrize("n,seed", [(1, 0), (4, 1), (7, 2), (10, 3)])
def test_witness_plan_solves_the_problem_for_val_and_our_validator(tmp_path, val, n, seed):
    problem = _problem(n, seed)
    path = tmp_path / "p.pddl"
    path.write_text(rv.rovers_pddl(problem))
    plan = rv.witness_plan(problem)
    verdict = val(DOMAIN, path, plan)
    assert verdict.valid, verdict.output[-800:]
    assert api.load(DOMAIN, path).validate(parse_plan(plan)).valid


def test_counts_out_of_range_are_refused():
    with pytest.raises(ValueError, match="waypoints must be from 2"):
        rv.random_rovers(rovers=1, waypoints=1, cameras=1, objectives=1,
                         rng=np.random.default_rng(0))


def test_a_small_problem_is_solved_and_val_valid(tmp_path, val):
    """IPC's second size (one rover, five waypoints) with recharges in its
    witness: the first valid plan, checked by VAL."""
    problem = _problem(2, 5)
    path = tmp_path / "p.pddl"
    path.write_text(rv.rovers_pddl(problem))
    out = api.solve(api.load(DOMAIN, path),
                    GAConfig(stop_when_feasible=True, generations=200), seed=0)
    assert out.validation.valid
    verdict = val(DOMAIN, path, format_plan(out.scheduled))
    assert verdict.valid, verdict.output[-800:]
