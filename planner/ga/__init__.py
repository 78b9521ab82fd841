"""The genetic planner of the paper, over grounded PDDL tasks.

>>> import numpy as np
>>> from planner.ga import GAConfig, evolve
>>> result = evolve(task, GAConfig(population=100), rng=np.random.default_rng(0))  # doctest: +SKIP
>>> result.feasible, result.actions                                               # doctest: +SKIP

Three rooms, each importing only those below it (docs/design.md):
:mod:`~planner.ga.sim` (compiled arrays, the numba kernels, fitness: how a
chromosome is executed and scored), :mod:`~planner.ga.heuristics` (the
constructor, warm-start seeds), :mod:`~planner.ga.search` (the loops
``evolve`` and ``evolve_front``, the operators, the memetic polish).
Beside them :mod:`~planner.ga.config` (every knob) and
:mod:`~planner.ga.encoding` (agents, tasks, genes), which all three use.
"""

from planner.ga.config import GAConfig
from planner.ga.encoding import Encoding, build_encoding, decode, infer_agent_type
from planner.ga.search.algorithm import EvolutionResult, GenerationStats, Improvement, evolve
from planner.ga.search.state import StopReason
from planner.ga.search.toolbox import Toolbox, default_toolbox
from planner.ga.sim.fitness import Fitness, FitnessModel, evaluate, prepare

__all__ = ["Encoding", "EvolutionResult", "Fitness", "FitnessModel", "GAConfig",
           "GenerationStats", "Improvement", "StopReason", "Toolbox", "build_encoding", "decode",
           "default_toolbox", "evaluate", "evolve", "infer_agent_type", "prepare"]
