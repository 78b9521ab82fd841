"""The regression net: seeded runs of the GA give exactly the pinned results.

A change that is meant to keep the search's results (a restructuring, a
speed-up) must keep every pin bit-identical; one that is worth a different
result re-pins in a commit of its own (``python -m tests.ga.regression_cases``).
"""

from __future__ import annotations

import json

import pytest

from tests.conftest import BENCHMARKS
from tests.ga.regression_cases import PINS, cases, run

PINNED = json.loads(PINS.read_text())


@pytest.mark.parametrize("key, domain, problem, fields, seed",
                         cases(BENCHMARKS), ids=lambda v: v if isinstance(v, str) else "")
def test_seeded_run_gives_the_pinned_result(key, domain, problem, fields, seed):
    if not problem.is_file():
        pytest.skip(f"{problem} not found")
    assert run(domain, problem, fields, seed) == PINNED[key]
