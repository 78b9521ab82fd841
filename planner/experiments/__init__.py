"""The paper's experiments (Tables II and III, Figs. 5, 6 and 8).

:mod:`~planner.experiments.runner` (seeded runs, local pool or Dask,
resumable), :mod:`~planner.experiments.tables` (statistics, CSV),
:mod:`~planner.experiments.plots` (figures), :mod:`~planner.experiments.cli`
(the ``generate`` and ``experiment`` subcommands).
"""

from planner.experiments.runner import (GENERATIONS, POPULATIONS, Experiment, ExperimentOutcome,
                                        Job, RunResult, RunSpec, Setting, generations_experiment,
                                        population_experiment, quick_experiment, read_runs,
                                        run_experiment, run_seed)
from planner.experiments.tables import SummaryRow, summarize

__all__ = ["GENERATIONS", "POPULATIONS", "Experiment", "ExperimentOutcome", "Job", "RunResult",
           "RunSpec", "Setting", "SummaryRow", "generations_experiment", "population_experiment",
           "quick_experiment", "read_runs", "run_experiment", "run_seed", "summarize"]
