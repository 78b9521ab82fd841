"""Issue 3 item 6: instances 1 to 3 of the seven IPC benchmark domains are solved by
the genetic planner, and VAL accepts every plan it writes.

The runs stop at the first feasible plan (``stop_when_feasible``) so that the 21
instances take well under two minutes together; quality is the benchmark's business
(bench/), validity is checked here, by our validator and by VAL.
"""

from __future__ import annotations

import numpy as np
import pytest

from planner.ga import GAConfig, evolve
from planner.plans.planfile import format_plan
from planner.plans.schedule import plan_of
from planner.plans.validate import validate

from ..conftest import instance

DOMAINS = ("blocks", "gripper", "logistics", "satellite", "satellite-time-simple",
           "satellite-time", "satellite-numeric")
FAST = GAConfig(population=200, generations=2000, stop_when_feasible=True)


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("domain", DOMAINS)
def test_instance_is_solved_and_val_accepts_the_plan(domain, n, val):
    from planner.grounding import ground
    from planner.pddl import load
    d, p = instance(domain, n)
    task = ground(*load(d, p))
    res = evolve(task, FAST, rng=np.random.default_rng(100 + n))
    assert res.feasible, (res.counts, res.generations)
    plan = plan_of(res.task, res.actions, res.step_agents, res.start, res.duration)
    v = validate(task, plan)
    assert v.valid, v.message
    verdict = val(d, p, format_plan(plan))
    assert verdict.valid, verdict.output
