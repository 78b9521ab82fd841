"""Execute a chromosome with the readable semantics oracle.

The same walk as the compiled kernel (:mod:`planner.ga.sim.kernel`), written
with :mod:`planner.grounding.semantics` one step at a time.  It is how the
best chromosome is turned into its applied action sequence, and the
reference the kernel is tested against.  A step that would take a bounded
fluent outside its bounds fails, as a step whose condition fails does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.ga.encoding import Encoding, decode
from planner.grounding import semantics as sem
from planner.grounding.interference import sequential_duration
from planner.grounding.bounds import bound_conditions
from planner.grounding.task import Condition, Effect, GroundTask


@dataclass(frozen=True)
class Simulation:
    """What executing a chromosome's decoded plan gives.

    actions, agents: the applied steps (grounded action, agent), in order.
    precondition: unsatisfied start conditions of skipped steps, summed.
    postcondition: failed over-all/end conditions of skipped steps, summed.
    orphan: task genes before any agent gene.  unbound: task genes the
    segment's agent cannot do.  goal: unsatisfied goal atoms (the best
    alternative).  state: the final state.
    """

    actions: tuple[int, ...]
    agents: tuple[int, ...]
    precondition: int
    postcondition: int
    orphan: int
    unbound: int
    goal: int
    state: sem.State


def _unkept(task: GroundTask, effect: Effect, state: sem.State, d: float) -> int:
    """How many of the conditions that keep the task's bounds through
    ``effect`` fail in ``state``: a step leaving a bound fails, as in the
    kernel, which has them among its conditions (planner.grounding.bounds)."""
    if task.bounds is None:
        return 0
    return sem.unsatisfied(Condition(numeric=bound_conditions(task, effect)), state, d).count()


def simulate(task: GroundTask, enc: Encoding, chromosome: np.ndarray) -> Simulation:
    """Run the decoded steps of ``chromosome`` (skipping failing ones)."""
    state = sem.State(np.asarray(task.init, dtype=bool).copy(),
                      np.asarray(task.init_values, dtype=float).copy())
    acts, ags = [], []
    pre = post = orphan = unbound = 0
    for step in decode(enc, chromosome):
        if step.agent < 0:
            orphan += 1
            continue
        if step.action < 0:
            unbound += 1
            continue
        a = task.actions[step.action]
        d = sem.evaluate(sequential_duration(a, bool(task.durative)), state.values)
        n0 = sem.unsatisfied(a.start, state, d).count() + _unkept(task, a.start_effect, state, d)
        if n0:
            pre += n0
            continue
        if a.durative:
            s1 = sem.apply(a.start_effect, state, d)
            n1 = (sem.unsatisfied(a.overall, s1, d).count() + sem.unsatisfied(a.end, s1, d).count()
                  + _unkept(task, a.end_effect, s1, d))
            if n1:
                post += n1
                continue
            state = sem.apply(a.end_effect, s1, d)
        else:
            state = sem.apply(a.start_effect, state, d)
        acts.append(step.action)
        ags.append(step.agent)
    goal = min((sem.unsatisfied(g, state).count() for g in task.goal), default=0)
    return Simulation(tuple(acts), tuple(ags), pre, post, orphan, unbound, goal, state)
