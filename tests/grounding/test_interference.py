"""The bulk reads/writes table (the kernel compiler's) against the per-action
:func:`planner.grounding.interference.reads_writes` (the scheduler's): one
interference model, two layouts, which must agree row by row."""

from __future__ import annotations

import numpy as np
import pytest

from planner import api
from planner.grounding.conditional import split_conditional_effects
from planner.grounding.interference import reads_writes, reads_writes_table
from tests.conftest import ROOT, instance
from tests.ga.tasks import robots_task, rover_task


def _case(name: str):
    if name == "robots":
        return robots_task()
    if name == "rover":
        return rover_task()
    if name.startswith("bench:"):
        domain, n = name[len("bench:"):].split("#")
        return api.load(*instance(domain, int(n))).task
    domain, problem = name.split("|")
    return api.load(ROOT / domain, ROOT / problem).task


CASES = ["robots", "rover",
         "domains/underwater.pddl|problems/underwater/case-study.pddl",
         "domains/blocksworld.pddl|problems/blocksworld/p01.pddl",
         "domains/briefcase.pddl|problems/briefcase/p01.pddl",
         "bench:satellite-numeric#2", "bench:satellite-time#2", "bench:logistics#2"]


@pytest.mark.parametrize("case", CASES)
def test_table_rows_are_the_sorted_sets_of_reads_writes(case):
    task = split_conditional_effects(_case(case))   # as the GA compiles it
    reads, writes = reads_writes_table(task)
    assert reads.dtype == writes.dtype == np.int32
    assert len(reads) == len(writes) == len(task.actions)
    for i, a in enumerate(task.actions):
        r, w = reads_writes(task, a)
        assert reads[i][reads[i] >= 0].tolist() == sorted(r)
        assert writes[i][writes[i] >= 0].tolist() == sorted(w)
        assert (reads[i][len(r):] == -1).all() and (writes[i][len(w):] == -1).all()
    widths = [max([len(reads_writes(task, a)[k]) for a in task.actions] + [1]) for k in (0, 1)]
    assert [reads.shape[1], writes.shape[1]] == widths


def test_table_refuses_conditional_effects():
    task = _case("domains/briefcase.pddl|problems/briefcase/p01.pddl")
    assert any(a.start_effect.conditional or a.end_effect.conditional for a in task.actions)
    with pytest.raises(ValueError, match="conditional effects"):
        reads_writes_table(task)
