"""planner: a PDDL-driven genetic planner.

Layers (see docs/design.md): :mod:`planner.pddl` (parse and check),
:mod:`planner.grounding` (ground into arrays), :mod:`planner.ga` (the
genetic search of Miloradović et al.), :mod:`planner.plans` (schedule,
validate, plan files), :mod:`planner.report` (Gantt charts),
:mod:`planner.compare` (other planners, the unified-planning engine),
:mod:`planner.experiments` (the paper's tables).  :mod:`planner.api` is the
short way in; ``planner`` on the command line the shortest.
"""

__version__ = "0.1.0"
