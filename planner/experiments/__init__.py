"""The paper's experiments (Tables II and III, Figs. 5, 6 and 8).

:mod:`~planner.experiments.runner` (seeded runs, local pool or Dask,
resumable), :mod:`~planner.experiments.tables` (statistics, CSV),
:mod:`~planner.experiments.plots` (figures), :mod:`~planner.experiments.cli`
(the ``generate`` and ``experiment`` subcommands).

The names below are imported on first use (PEP 562), so that the command
line, which imports :mod:`~planner.experiments.cli` to build its parser,
does not load the runner (numba, the search) before it starts its clock.
"""

from __future__ import annotations

import importlib
from typing import Any

_FROM_RUNNER = ("GENERATIONS", "POPULATIONS", "Experiment", "ExperimentOutcome", "Job",
                "RunResult", "RunSpec", "Setting", "generations_experiment",
                "population_experiment", "quick_experiment", "read_runs", "run_experiment",
                "run_seed")
_FROM_TABLES = ("SummaryRow", "summarize")

__all__ = sorted(_FROM_RUNNER + _FROM_TABLES)


def __getattr__(name: str) -> Any:
    if name in _FROM_RUNNER or name in _FROM_TABLES:
        module = "runner" if name in _FROM_RUNNER else "tables"
        value = getattr(importlib.import_module(f"planner.experiments.{module}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'planner.experiments' has no attribute {name!r}")
