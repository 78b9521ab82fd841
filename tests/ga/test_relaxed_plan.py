"""The compiled relaxed plan extraction and the compiled successor check
(:func:`planner.ga.heuristics.relaxation._relaxed_plan`,
:func:`planner.ga.heuristics.state_space._applicable`) give what their
definitions give (the extraction a fact at a time in Python, each action
checked by :meth:`Constructor.applicable`), on the states of random walks
over real tasks."""

from __future__ import annotations

import numpy as np
import pytest

from planner.ga.heuristics.construct import RelaxedPlan
from planner.ga.heuristics.state_space import Successors

from ..conftest import BENCHMARKS, ipc_extra
from .searches import constructor

TASKS = [("ipc-2011/storage-temporal-satisficing", 1),
         ("ipc-2014/driver-log-temporal-satisficing", 2),
         ("satellite-numeric", 5), ("logistics", 2)]


def _files(name: str, n: int):
    if name.startswith("ipc-"):
        return ipc_extra(name, n)
    folder = BENCHMARKS / name
    if not folder.exists():
        pytest.skip(f"{folder} not found")
    return folder / "domain.pddl", folder / "instances" / f"instance-{n}.pddl"


@pytest.mark.parametrize("name, n", TASKS)
def test_compiled_relaxed_plan_and_successors_match_their_definitions(name, n):
    _model, con = constructor(*_files(name, n))
    succ = Successors(con)
    rng = np.random.default_rng(0)
    st, vs = con.init.copy(), con.init_values.copy()
    goal = [int(g) for g in con.goal]
    for _ in range(30):
        _h, ha = con.h_add(st)
        assert RelaxedPlan(con, st, ha).run(goal) == RelaxedPlan(con, st, ha).run_stepwise(goal)
        steps = succ(st, vs).tolist()
        assert steps == [a for a in range(con.A) if con.applicable(a, st, vs)]
        if not steps:
            break
        con.apply(int(rng.choice(steps)), st, vs)
