"""Plans as data: what a plan file holds, before it is checked.

A plan is a tuple of steps.  A sequential plan's steps have ``start`` None
(their order is the plan); a temporal plan's steps have a start time and a
duration.  Times are floats in plan-file units; files are written with three
decimals (see :mod:`planner.plans.planfile`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from planner.errors import SourceSpan


@dataclass(frozen=True)
class PlanStep:
    """One line of a plan: ``[start:] (name args...) [[duration]]``.

    ``name`` and ``args`` are lower-case; ``agent`` is the object that acts,
    when known (filled in by the genetic planner, not read from files).
    """

    name: str
    args: tuple[str, ...]
    start: float | None = None
    duration: float | None = None
    agent: str | None = None
    span: SourceSpan | None = field(default=None, compare=False, repr=False)

    @property
    def label(self) -> str:
        return "(" + " ".join((self.name,) + self.args) + ")"


@dataclass(frozen=True)
class Plan:
    steps: tuple[PlanStep, ...]
    temporal: bool = False
    source: str | None = None  # file name, for messages

    def __len__(self) -> int:
        return len(self.steps)
