"""Grounding: the lifted model -> a numbered, array-based GroundTask."""

from planner.grounding.diagnose import diagnose_instance
from planner.grounding.grounder import GroundingLimits, ground
from planner.grounding.task import GroundTask

__all__ = ["GroundTask", "GroundingLimits", "diagnose_instance", "ground"]
