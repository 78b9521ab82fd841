"""The memory estimate checked before a run: refuses what cannot fit, lets
through every size the tests, the README and bench/ use."""

from __future__ import annotations

import pytest

from planner import api
from planner.errors import PlannerError
from planner.ga import GAConfig
from planner.ga.search.memory import check_memory, estimate_bytes, fitness_row_bytes
from tests.conftest import ROOT

CASE = (ROOT / "domains" / "underwater.pddl", ROOT / "problems" / "underwater" / "case-study.pddl")


@pytest.fixture(scope="module")
def case():
    return api.load(*CASE).task


def test_estimate_grows_with_population_width_and_facts():
    base = estimate_bytes(1000, 50, 100, 5)
    assert estimate_bytes(2000, 50, 100, 5) == 2 * base
    assert estimate_bytes(1000, 60, 100, 5) > base
    assert estimate_bytes(1000, 50, 200, 5) > base
    assert fitness_row_bytes(100, 5) == 40 + 1 + 48 + 16 + 200 + 40   # 12 counts


def test_sizes_in_use_pass_on_a_small_machine(case):
    # the largest population of Table II, and bench_memory's largest size
    assert check_memory(case, GAConfig(population=600), available=2**30) < 5 * 2**20
    assert check_memory(case, GAConfig(population=100_000), available=2**30) < 400 * 2**20


def test_a_population_too_large_is_refused_with_the_figure(case):
    with pytest.raises(PlannerError) as err:
        check_memory(case, GAConfig(population=10_000_000), available=8 * 2**30)
    text = err.value.render()
    assert "population 10000000 needs at least 33.5 GB of memory" in text
    assert "8.0 GB is available" in text and "hint: use --population 2400000 or fewer" in text
