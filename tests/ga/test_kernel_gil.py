"""The search kernels' entry points release the GIL (issue 10, item 4).

``planner solve --time-limit S`` ends the process from a timer thread; a
kernel call that held the GIL would keep that thread from running until it
returned (a polish neighbourhood of a 20 x 60 mission is 1-2 s of one call
on a loaded machine: bench/bench_wall.py), so the wall came that late.
"""

from __future__ import annotations

import pytest

from planner.ga.heuristics import relaxation
from planner.ga.sim import kernel


@pytest.mark.parametrize("entry", [kernel.evaluate_rows, kernel.insert_achievers,
                                   relaxation._h_add], ids=lambda d: d.py_func.__name__)
def test_the_kernels_called_from_python_release_the_gil(entry):
    assert entry.targetoptions.get("nogil") is True
