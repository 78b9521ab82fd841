"""The kernel's arrays (and encoding) of a restated task: built once, reused by re-plans.

A re-plan's state task is often the old task restated
(:func:`planner.grounding.restate.restate`): the same ``actions`` tuple,
another initial state and goal.  Laying out the actions as padded arrays
(:func:`planner.ga.sim.compiled.compile_task`) is then the same work each time
(a large share of a re-plan: docs/tuning.md#the-simulation-kernels), so the
arrays are kept with the actions tuple the restated tasks share
(:func:`planner.grounding.restate.shared`, a dict in its
:class:`~planner.grounding.task.ActionTables`: the arrays go with it), and a
restated task gets them with its own initial state, goal and energy
coefficients (:func:`with_state`).  Nothing is kept for actions no re-plan
asked to keep (:func:`~planner.grounding.restate.keep_for_replans`):
``planner solve`` keeps no arrays.
"""

from __future__ import annotations

import dataclasses

from planner.ga.sim.compiled import CompiledTask, state_fields
from planner.ga.encoding import Encoding, build_encoding
from planner.grounding.restate import shared
from planner.grounding.task import GroundTask


def lookup(task: GroundTask, key: tuple) -> CompiledTask | None:
    """The kept arrays of ``task``'s actions (``key``: what else they depend
    on), with ``task``'s state and goal, or None."""
    per = shared(task)
    got = None if per is None else per.get(("compiled",) + key)
    return None if got is None else with_state(got, task, key[0])


def keep(task: GroundTask, key: tuple, comp: CompiledTask) -> None:
    """Keep ``comp`` for ``task``'s actions when they are a restated root's."""
    per = shared(task)
    if per is not None:
        per[("compiled",) + key] = comp


def encoding(task: GroundTask, agent_type: str | None) -> Encoding:
    """:func:`~planner.ga.encoding.build_encoding` of ``task``, kept for a
    restated root's actions (it reads only the actions and objects)."""
    per = shared(task)
    got = None if per is None else per.get(("encoding", agent_type))
    if got is None:
        got = build_encoding(task, agent_type)
        if per is not None:
            per[("encoding", agent_type)] = got
    return got


def with_state(comp: CompiledTask, task: GroundTask, energy_fluent: str | None
               ) -> CompiledTask:
    """``comp`` (compiled from a task with ``task``'s actions) with
    ``task``'s initial state, goal and energy coefficients, the parts of
    :func:`~planner.ga.sim.compiled.compile_task` that depend on them, laid out
    as it does."""
    if comp.num_facts != task.num_facts or comp.num_fluents != task.num_fluents:
        raise ValueError("the compiled arrays are of another task")
    return dataclasses.replace(comp, **state_fields(task, energy_fluent))
