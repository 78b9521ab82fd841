"""Every knob of the genetic planner, in five groups.

:class:`GAConfig` is frozen: a run is described by one value that can be
printed, compared and stored with its results.  It is built from flat
keywords (``GAConfig(population=100, time_limit=30)``: the CLI, the
unified-planning engine and the experiments pass them so) or from the
groups, and every field reads flat too (``config.population`` is
``config.search.population``).  How the defaults were chosen, with the
measurements, is in docs/tuning.md.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any, Literal

from planner.tolerance import VAL_TOLERANCE

Objective = Literal["auto", "makespan", "energy", "weighted"]
OperatorSet = Literal["paper", "informed"]
# With a time limit, does the search go on past ``generations``?  "none": no
# (the generations are the bound); "plan": while no valid plan is found;
# "limit": also then, improving it, until the limit (docs/tuning.md).
Extend = Literal["none", "plan", "limit"]


def _rates(group: Any, *names: str) -> None:
    for name in names:
        v = getattr(group, name)
        if not 0.0 <= v <= 1.0:
            raise ValueError(f"{name} must be in [0, 1], got {v}")


@dataclass(frozen=True)
class Search:
    """How the population evolves (the paper's section III)."""

    population: int = 200              # individuals (the paper: 100-200)
    inactive_genes: int = 10           # K: inactive genes kept beyond the longest active part
    initial_length: int | None = None  # active genes at first; None: 2 x goal atoms + agents, >= 4
    elite: int = 2                     # individuals copied unchanged into the next generation
    crossover_rate: float = 0.9        # chance that a pair of parents is crossed, else copied
    mutation_start: float = 0.05       # chance of each mutation of a child, first generation,
    mutation_end: float = 0.15         # rising linearly to this in the last
    mutation_schedule: Literal["linear", "constant"] = "linear"   # "constant": mutation_start only
    agent_gene_rate: float = 0.15      # chance that a random new active gene is an agent gene
    operators: OperatorSet = "informed"  # "paper": its operators; "informed": also repairs
    seed_fraction: float = 0.05        # informed: share of the first population constructed (construct.py)
    restart_after: int | None = 30     # no plan yet: redraw all but the elite after N idle gens.
    # with a plan: after N idle gens the basin ends as a run does (its best
    # polished) and a new first population starts another basin, the best
    # kept aside (docs/tuning.md#basin_after-default-150-restarts-that-leave-the-basin)
    basin_after: int | None = 150
    agent_type: str | None = None      # the type whose objects are the agents; None: inferred
    threads: int = 1                   # threads walking a batch side by side (ga.sim.lanes);
                                       # results do not depend on it

    def __post_init__(self) -> None:
        if self.population < 2:
            raise ValueError("population must be at least 2")
        if not 0 <= self.elite < self.population:
            raise ValueError("elite must be in [0, population)")
        if self.inactive_genes < 0:
            raise ValueError("inactive_genes must be >= 0")
        if self.threads < 1:
            raise ValueError("threads must be at least 1")
        for name in ("restart_after", "basin_after"):
            if getattr(self, name) is not None and getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1 (or None)")
        _rates(self, "crossover_rate", "mutation_start", "mutation_end", "agent_gene_rate",
               "seed_fraction")
        if self.operators not in ("paper", "informed"):
            raise ValueError(f"unknown operator set {self.operators!r}")


@dataclass(frozen=True)
class Informed:
    """The informed operators (``operators="informed"`` only): a failing
    step gets an achiever of what it missed inserted before it (the case
    study's "GA generates Task 2 before Task 3"), or is dropped."""

    informed_rate: float = 0.5   # chance that a child is a repaired copy of its parent
    repair_steps: int = 3        # achiever insertions per repair (a chain of missing facts)
    balance_rate: float = 0.5    # chance that a goal atom goes to the agent that would finish first
    # chance that a repaired row short of a numeric condition by about k
    # steps gets a step (or a short cycle) that moves it repeated k times
    # instead (search/repetition.py repeat_genes; numeric tasks only)
    repeat_rate: float = 0.3

    def __post_init__(self) -> None:
        _rates(self, "informed_rate", "balance_rate", "repeat_rate")
        if self.repair_steps < 1:
            raise ValueError("repair_steps must be >= 1")


@dataclass(frozen=True)
class Costs:
    """The fitness (the paper's eq. 2-5): the objective, its penalties and
    awards, in "actions" (one action costs about 1 after scaling)."""

    objective: Objective = "auto"      # makespan (eq. 2), energy (3), weighted (4); auto: :metric
    w_time: float = 1.0                # W_i of eq. 4 (weighted objective only)
    w_energy: float = 1.0              # W_j of eq. 4 (weighted objective only)
    w_agents: float = 0.1              # W_k of eq. 2: weight of the sum of agents' finish times
    time_scale: float | None = None    # eq. 2's unit; None: an action's mean duration at the start
    energy_scale: float | None = None  # eq. 3's unit; None: an action's mean energy at the start
    energy_fluent: str | None = None   # function whose decrease is energy; None: :metric, durations
    p_precondition: float = 10.0       # per unsatisfied start condition of a step
    p_postcondition: float = 10.0      # per failed over-all or end condition
    p_goal: float = 30.0               # per unsatisfied goal atom (the paper's missing main task)
    p_premature: float = 30.0          # per goal atom held before one ordered before it (sim/orders.py)
    p_no_agent: float = 100.0          # the chromosome has no agent gene
    p_orphan: float = 10.0             # per task gene before the first agent gene
    p_unbound: float = 10.0            # per task gene its agent cannot do
    p_idle_agent: float = 5.0          # per agent doing nothing for the goal (soft: still valid)
    award_feasible: float = 100.0      # subtracted when every penalty is 0 (a valid plan)
    award_agent: float = 1.0           # subtracted per agent whose plan contributes
    epsilon: float = VAL_TOLERANCE     # separation of interfering happenings in the schedule

    def __post_init__(self) -> None:
        if self.objective not in ("auto", "makespan", "energy", "weighted"):
            raise ValueError(f"unknown objective {self.objective!r}")
        if self.epsilon <= 0:
            raise ValueError("epsilon must be positive")


@dataclass(frozen=True)
class Polishing:
    """The local search (:func:`planner.ga.search.local.polish`): a hill climb
    over plan-preserving edits, with kicks that hand main tasks to other
    agents; only cheaper feasible plans are taken."""

    polish: bool = True                # polish the best feasible individual before reporting it
    polish_every: int | None = 50      # also every N generations, for the worst; None/0: at the end
    polish_starts: int = 3             # final polish from the best and N - 1 other feasible plans
    # the final polish simulates at most this many times the individuals the
    # search simulated before it (a bound in work, not time: a seeded run stays
    # reproducible); None: no bound but local.LONG's counts.  3 keeps what the
    # default runs use and cuts the polishes of short searches (see
    # docs/tuning.md#polish_share-default-3-the-final-polishs-bound-in-work)
    polish_share: float | None = 3.0

    def __post_init__(self) -> None:
        if self.polish_starts < 1:
            raise ValueError("polish_starts must be >= 1")
        if self.polish_share is not None and not self.polish_share >= 0:
            raise ValueError("polish_share must be >= 0 (or None)")
        if self.polish_every is not None and self.polish_every < 0:
            raise ValueError("polish_every must be >= 0")


@dataclass(frozen=True)
class Stopping:
    """When the run ends: whichever applies first (also ``should_stop`` and
    Ctrl-C)."""

    generations: int = 500             # the paper's criterion
    target_cost: float | None = None   # the best cost is at most this
    patience: int | None = None        # this many generations without improvement
    time_limit: float | None = None    # seconds: a wall for the whole run, the final polish too
    stop_when_feasible: bool = False   # the first feasible individual
    extend: Extend = "limit"           # with time_limit, past `generations`: see Extend

    def __post_init__(self) -> None:
        if self.generations < 0:
            raise ValueError("generations must be >= 0")
        if self.extend not in ("none", "plan", "limit"):
            raise ValueError(f"unknown extend {self.extend!r}")


_GROUPS: dict[str, type] = {"search": Search, "informed": Informed, "costs": Costs,
                            "polishing": Polishing, "stopping": Stopping}
_GROUP_OF: dict[str, str] = {f.name: g for g, cls in _GROUPS.items() for f in fields(cls)}
_REMOVED = {name: "measured to be of no use (docs/tuning.md)"
            for name in ("gene_cost", "compact_rate", "final_far", "final_pairs")}
_REMOVED.update(final_kicks="the final polish's budget: planner.ga.search.local.LONG",
                final_width="the final polish's budget: planner.ga.search.local.LONG")


@dataclass(frozen=True, init=False)
class GAConfig:
    """Parameters of :func:`planner.ga.evolve`, in five groups; see each
    group for its fields, all of which are also keywords and attributes
    of GAConfig itself."""

    search: Search
    informed: Informed
    costs: Costs
    polishing: Polishing
    stopping: Stopping

    def __init__(self, search: Search | None = None, informed: Informed | None = None,
                 costs: Costs | None = None, polishing: Polishing | None = None,
                 stopping: Stopping | None = None, **changes: Any) -> None:
        given = dict(search=search, informed=informed, costs=costs, polishing=polishing,
                     stopping=stopping)
        by_group: dict[str, dict[str, Any]] = {g: {} for g in _GROUPS}
        for name, value in changes.items():
            if name not in _GROUP_OF:
                why = f" (removed: {_REMOVED[name]})" if name in _REMOVED else ""
                raise TypeError(f"GAConfig has no field {name!r}{why}")
            by_group[_GROUP_OF[name]][name] = value
        for g, cls in _GROUPS.items():
            group = given[g] if given[g] is not None else cls()
            object.__setattr__(self, g, replace(group, **by_group[g]) if by_group[g] else group)

    @classmethod
    def paper(cls, **changes: Any) -> "GAConfig":
        """The paper's settings: its operators only, population 100, 500
        generations, crossover always, mutation rising from 1 % to 10 %, no
        restarts, no polishing."""
        base = dict(operators="paper", population=100, generations=500, crossover_rate=1.0,
                    mutation_start=0.01, mutation_end=0.10, restart_after=None,
                    basin_after=None, polish=False, polish_every=None, p_premature=0.0)
        base.update(changes)
        return cls(**base)

    def mutation_rate(self, generation: int) -> float:
        """The mutation probability at ``generation`` (0-based)."""
        s = self.search
        if s.mutation_schedule == "constant" or self.stopping.generations <= 1:
            return s.mutation_start
        frac = min(1.0, generation / (self.stopping.generations - 1))
        return s.mutation_start + (s.mutation_end - s.mutation_start) * frac

    def with_(self, **changes: Any) -> "GAConfig":
        """A copy with some fields (flat names) or groups changed."""
        groups = {g: getattr(self, g) for g in _GROUPS}
        groups.update({k: changes.pop(k) for k in list(changes) if k in _GROUPS})
        return GAConfig(**groups, **changes)

    def as_dict(self) -> dict[str, Any]:
        """Every field by its flat name (what a results file records)."""
        return {name: getattr(self, name) for name in _GROUP_OF}

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The flat names of every field, group by group."""
        return tuple(_GROUP_OF)


def _flat(group: str, name: str) -> property:
    return property(lambda self: getattr(getattr(self, group), name),
                    doc=f"``{group}.{name}``")


for _name, _group in _GROUP_OF.items():
    setattr(GAConfig, _name, _flat(_group, _name))
