"""The first plan's searches set up on a domain and problem file, as the
planner sets them up (:class:`planner.ga.search.init.FirstPlan`), for the
tests of the searches themselves."""

from __future__ import annotations

from pathlib import Path

from planner import api
from planner.ga import GAConfig
from planner.ga.heuristics.construct import Constructor
from planner.ga.sim.fitness import FitnessModel, prepare


def constructor(d: Path | str, p: Path | str) -> tuple[FitnessModel, Constructor]:
    """(the fitness model, the constructor) of the task in files ``d``, ``p``
    under the default configuration."""
    model = prepare(api.load(d, p).task, GAConfig())
    task = model.task
    con = Constructor(model.compiled, model.encoding, task.goal[0].pos,
                      task if model.ext is not None else None, task, model.eps)
    return model, con
