"""The genetic planner of the paper, over grounded PDDL tasks.

>>> import numpy as np
>>> from planner.ga import GAConfig, evolve
>>> result = evolve(task, GAConfig(population=100), rng=np.random.default_rng(0))  # doctest: +SKIP
>>> result.feasible, result.actions                                               # doctest: +SKIP

Modules: :mod:`~planner.ga.encoding` (agents, tasks, genes),
:mod:`~planner.ga.compiled` (padded arrays), :mod:`~planner.ga.kernel`
(compiled simulation), :mod:`~planner.ga.fitness` (eq. 2-5),
:mod:`~planner.ga.init`, :mod:`~planner.ga.selection`,
:mod:`~planner.ga.crossover`, :mod:`~planner.ga.mutation` (operators),
:mod:`~planner.ga.algorithm` (the loop), :mod:`~planner.ga.config`;
:mod:`~planner.ga.pareto` and :mod:`~planner.ga.front` (a Pareto front of plans).
"""

from planner.ga.algorithm import EvolutionResult, GenerationStats, Improvement, evolve
from planner.ga.config import GAConfig
from planner.ga.encoding import Encoding, build_encoding, decode, infer_agent_type
from planner.ga.fitness import Fitness, FitnessModel, evaluate, prepare

__all__ = ["Encoding", "EvolutionResult", "Fitness", "FitnessModel", "GAConfig",
           "GenerationStats", "Improvement", "build_encoding", "decode", "evaluate", "evolve",
           "infer_agent_type", "prepare"]
