"""Every knob of the genetic planner, with its default and why.

:class:`GAConfig` is frozen: a run is described by one value that can be
printed, compared and stored with its results.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Literal

Objective = Literal["auto", "makespan", "energy", "weighted"]
OperatorSet = Literal["paper", "informed"]


@dataclass(frozen=True)
class GAConfig:
    """Parameters of :func:`planner.ga.evolve`.

    Search
    ------
    population: individuals (the paper chose 100-200).
    generations: the paper's stopping criterion, 500.
    inactive_genes: K, inactive genes kept beyond the longest active part
        (the paper: more help early convergence; 0 is fastest and worst).
    initial_length: active genes of an initial chromosome; None: twice the
        number of goal atoms plus the number of agents, at least 4.
    elite: individuals copied unchanged to the next generation.
    crossover_rate: chance that a pair of parents is crossed (else copied).
    mutation_start, mutation_end: the per-operator mutation probability of
        an individual rises linearly from start to end over the run (the
        paper: 1-10 %, rising later); ``mutation_schedule="constant"`` keeps
        ``mutation_start``.
    agent_gene_rate: chance that a random active gene (initial population,
        growth, replace of a task gene stays a task gene) is an agent gene.
    operators: "paper" = exactly the paper's operators (rank selection,
        elitism, one-point crossover + fixing, swap/replace/shrink/growth);
        "informed" adds :func:`planner.ga.mutation.mut_insert_achiever` and
        :func:`planner.ga.mutation.mut_drop_failing` (the case study's "GA
        generates Task 2 before Task 3").  Measured (bench_ga.py --compare,
        3 seeds, 500 x 200): the paper's set solved 0 of 24 runs on gripper 3,
        blocks 2/4, satellite 4, satellite-time-simple 4, satellite-numeric
        2 and logistics 1/3 (a random step usually fails, costs a penalty,
        and the population shrinks to the empty plan); the informed set
        solved 23/24, the first feasible plan after a median of 8-33
        generations (176 on satellite-numeric 2).
    informed_rate: chance that a child is, instead of a crossover child, a
        repaired copy of its parent (informed operators only).
    repair_steps: rounds of achiever insertion in one repair, re-evaluating
        in between, so that a chain of missing preconditions (a package
        needing a truck, an airport, a plane) is filled backwards in one
        go; 1 = a single insertion.  Measured on 12 harder instances x 3
        seeds (logistics 1-3, blocks 2/4/5, satellite-numeric 1/2/4, ...):
        1 step solved 12/36, 3 steps 33/36, 6 steps 32/36.
    balance_rate: chance that an informed repair of an unsatisfied goal atom
        gives it to the agent that would finish it first (load balancing,
        see :func:`planner.ga.mutation.mut_insert_achiever`) instead of an
        achiever of lowest relaxed level, ties at random; 0 = the choice
        before balancing.  Informed operators only; used by polishing too.
        Measured (case study, population 100 x 500, 30 seeds): median
        makespan 3570 -> 3298 (0 -> 0.5), best 2491 either way.
    gene_cost: bloat control, a cost per active gene (agent and task genes;
        in the units of the cost, where one action's duration is about 1),
        informed operators only (the paper's fitness has no such term).
        Among individuals of equal feasibility it prefers the lean ones.
        Measured (case study, population 100 x 500, 10 seeds, with
        compact_rate 0.3): 0.2 cut the reported chromosome from 39 to 31
        genes and the run from 6.0 to 4.4 s but worsened the median makespan
        3137 -> 3455 (it trades makespan for genes, also in polishing);
        0.02: 32.5 genes, median 3158.  Off by default.
    compact_rate: chance that a child's redundant agent genes (an agent
        gene starting an empty segment, or repeating the current agent:
        :func:`planner.ga.mutation.redundant_agent_genes`) are removed
        (:func:`planner.ga.mutation.mut_compact`); the decoded plan, and so
        the fitness, stays identical, only the chromosome gets shorter.
        Informed operators only.  Measured: with polishing off (population
        200 x 500, 3 seeds) 0.3 gives 45 instead of 54 genes, 1.8 s and
        median makespan 6615 (9579 without); with the defaults it changes
        the trajectory but not the result's quality (population 100 x 500,
        10 seeds: median 3126 vs 3137; 30 seeds: 3197 vs 3137, best 2491),
        so it is off by default.  (Precondition-failed steps need no such
        cleanup: they already cost ``p_precondition`` each, and
        :func:`planner.ga.mutation.mut_drop_failing` removes them.)

    polish: hill-climb the best feasible individual before it is reported
        (:func:`planner.ga.local.polish`: drop redundant steps, cut detours,
        retarget and reorder tasks; only feasible, cheaper neighbours are
        taken, and the plan is validated after scheduling as always).  Not
        done when the run is interrupted.
    polish_every: also polish the best feasible individual every this many
        generations (when it changed) and put it in the place of the worst
        (a memetic step); None or 0: only at the end.
    polish_starts: at the end, polish the best and up to this many - 1
        other distinct feasible individuals of the last population, and keep
        the cheapest result (local optima differ in how tasks are assigned
        to agents).  Polishing's kicks include giving one main task to
        another agent (:func:`planner.ga.local.transferred`) and its climb
        lets two agents trade their whole plans; measured as above: median
        3298 -> 3223 (transfers) -> 3137 (plan trades), worst 6985 -> 3681.
        8 starts -> 3 (with final_kicks 6, final_width 8): the same 30
        makespans' median 3137, best 2491, worst 3681, in 3.9 s instead of
        6.0 s a run (2 runs in parallel on 2 cores); 1 start: 10 seeds
        unchanged.
    final_kicks, final_width: the final polish of the best individual (not
        the other starts, nor the memetic polish during the run) makes up to
        ``final_kicks`` kicks and climbs from the ``final_width`` cheapest
        repaired kick results (:func:`planner.ga.local.polish`'s ``kicks``
        and ``width``; 3 and 3 elsewhere).  Cheap (one climb more per
        kick); on the case study (10 seeds) they changed no makespan: its
        local optima hold against these kicks.  Giving the memetic polish
        (``polish_every``) 6 kicks x 8 climbs too was measured (30 seeds):
        median 3120 instead of 3137, best 2491 either way, 4.7 s instead of
        3.9 s a run; not worth it, so it keeps 3 x 3.
    final_far, final_pairs: structural moves of the final polish of the
        best individual only (never with operators "paper", which does not
        polish).  ``final_far``: the climbs also cut detours across other
        steps (drop a task gene and re-aim the agent's next gene *of the
        same kind*, a schema with the same parameter types, where the
        dropped step fed it; or drop both: there and back); the single
        transfers are climbed as groups of their own (those off a
        *critical* agent, :func:`planner.ga.local.critical_agents`, the
        ones finishing at the makespan, and the others); each group's
        repaired starts are one per assignment of the main tasks
        (:func:`planner.ga.local.assignments`; not the current one), the
        ``2 * final_width`` cheapest first cleaned up (drops and detour
        cuts only) and the ``final_width`` cheapest after that climbed in
        full.  ``final_pairs``: also two main tasks at once
        (:func:`planner.ga.local.paired`: a trade between a critical agent
        and another, or two tasks of a critical agent to two other agents),
        settled and climbed as a further group.  A moved main task takes
        its dependent steps along (the data it produced is sent by whoever
        took it), and a trade keeps both received tasks.
        Measured (bench_acceptance.py, population 100 x 500, seeds 0-29,
        [seeds 30-59]; each seed's makespan is deterministic): neither:
        median 3137, best 2491; pairs only (first version): 3120; both
        (first version): median 2842, best 2491 (median/best 1.14), 8.2 s
        a run; dependents moved, trades kept, kinds, one start per
        assignment: 2838 (13 of 30 seeds at most 2620); cleaned-up ranking
        of the starts: median 2530, best 2491 (1.016); the run's own
        Generator for the repairs' tie-breaks instead of a fixed seed: 2838
        (14 of 30 at most 2620: each seed lands in one of a few basins,
        2491-2620 or 2838-3197, about as often); non-critical transfers as
        a group of their own (the default): median 2575 [2530], best 2491
        [2491], 17 [18] of 30 seeds at most 2620, 3.9 [3.4] s a run (2 in
        parallel).  Tried and left: ``final_width`` 4 (median 2838) or 12
        (no seed better), cleaning 3 or 4 x ``final_width`` starts (worse),
        ``final_kicks`` 10 (unchanged), the memetic polish with far moves
        (36 instead of 35 of 60 seeds at most 2620, 0.5 s more a run),
        critical agents within 3 % of the makespan with pairs from two
        of them (median 2932).  Both False restores the earlier search.
    (Polishing only at the end, ``polish_every=None``, is slower, 12.8 s
    instead of 6.0 s on the case study, and no better: the memetic polish
    during the run keeps the chromosomes the final climb starts from
    short.  Every 25 generations: 4.6 s, median 3146.)

    Cost (eq. 2-5)
    --------------
    objective: "makespan" (eq. 2), "energy" (eq. 3), "weighted" (eq. 4);
        "auto": the :metric's choice (total-time -> makespan, fluents ->
        energy), else makespan for durative tasks and energy (= number of
        actions) for instantaneous ones.
    w_time, w_energy: W_i, W_j of eq. 4 (weighted objective only).
    w_agents: W_k of eq. 2, weight of the sum of the agents' finish times.
    time_scale, energy_scale: normalisation of eq. 2 and 3; None estimates
        the mean duration / energy of one action at the initial state, so
        one action costs about 1 and the penalties below are in "actions".
    energy_fluent: function whose decrease is the energy (e.g. "fuel");
        None: from the :metric, else durations.
    p_precondition: per unsatisfied start condition of a decoded step.
    p_postcondition: per failed over-all or end condition.
    p_goal: per unsatisfied goal atom (the paper's missing main task).
    p_no_agent: the chromosome has no agent gene.
    p_orphan: per task gene before the first agent gene.
    p_unbound: per task gene its agent cannot do (no binding).
    p_idle_agent: per agent whose plan contributes nothing to the goal
        (writes no goal atom and nothing another agent reads).  A soft term:
        it does not make a plan infeasible, since such a plan is still valid.
    award_feasible: subtracted when all penalties are 0 (a valid plan).
    award_agent: subtracted per agent whose plan contributes.

    Stopping (any that applies)
    ---------------------------
    target_cost: stop when the best cost is at most this.
    patience: stop after this many generations without improvement.
    restart_after: while no feasible plan is found, every this many
        generations without improvement all but the elite are drawn anew
        (None: never; not in the paper).
    time_limit: seconds.
    stop_when_feasible: stop at the first feasible individual.

    Other
    -----
    agent_type: the agent type, None infers (planner.ga.encoding).
    epsilon: separation of interfering actions in the schedule.
    """

    population: int = 200
    generations: int = 500
    inactive_genes: int = 10
    initial_length: int | None = None
    elite: int = 2
    crossover_rate: float = 0.9
    mutation_start: float = 0.05
    mutation_end: float = 0.15
    mutation_schedule: Literal["linear", "constant"] = "linear"
    agent_gene_rate: float = 0.15
    operators: OperatorSet = "informed"
    informed_rate: float = 0.5
    repair_steps: int = 3
    balance_rate: float = 0.5
    gene_cost: float = 0.0
    compact_rate: float = 0.0

    objective: Objective = "auto"
    w_time: float = 1.0
    w_energy: float = 1.0
    w_agents: float = 0.1
    time_scale: float | None = None
    energy_scale: float | None = None
    energy_fluent: str | None = None
    p_precondition: float = 10.0
    p_postcondition: float = 10.0
    p_goal: float = 30.0
    p_no_agent: float = 100.0
    p_orphan: float = 10.0
    p_unbound: float = 10.0
    p_idle_agent: float = 5.0
    award_feasible: float = 100.0
    award_agent: float = 1.0

    polish: bool = True
    polish_every: int | None = 50
    polish_starts: int = 3
    final_kicks: int = 6
    final_width: int = 8
    final_pairs: bool = True
    final_far: bool = True

    target_cost: float | None = None
    patience: int | None = None
    restart_after: int | None = 30
    time_limit: float | None = None
    stop_when_feasible: bool = False

    agent_type: str | None = None
    epsilon: float = 0.01

    def __post_init__(self) -> None:
        if self.population < 2:
            raise ValueError("population must be at least 2")
        if self.generations < 0:
            raise ValueError("generations must be >= 0")
        if not 0 <= self.elite < self.population:
            raise ValueError("elite must be in [0, population)")
        if self.inactive_genes < 0:
            raise ValueError("inactive_genes must be >= 0")
        for name in ("crossover_rate", "mutation_start", "mutation_end", "agent_gene_rate",
                     "informed_rate", "balance_rate"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {v}")
        if self.objective not in ("auto", "makespan", "energy", "weighted"):
            raise ValueError(f"unknown objective {self.objective!r}")
        if self.operators not in ("paper", "informed"):
            raise ValueError(f"unknown operator set {self.operators!r}")
        if self.repair_steps < 1:
            raise ValueError("repair_steps must be >= 1")
        if self.gene_cost < 0 or not 0.0 <= self.compact_rate <= 1.0:
            raise ValueError("gene_cost must be >= 0 and compact_rate in [0, 1]")
        if self.final_kicks < 0 or self.final_width < 1:
            raise ValueError("final_kicks must be >= 0 and final_width >= 1")
        if self.polish_starts < 1:
            raise ValueError("polish_starts must be >= 1")
        if self.polish_every is not None and self.polish_every < 0:
            raise ValueError("polish_every must be >= 0")
        if self.epsilon <= 0:
            raise ValueError("epsilon must be positive")

    @classmethod
    def paper(cls, **changes) -> "GAConfig":
        """The paper's settings: its operators only, population 100, 500
        generations, crossover always, mutation rising from 1 % to 10 %, no
        restarts."""
        base = dict(operators="paper", population=100, generations=500, crossover_rate=1.0,
                    mutation_start=0.01, mutation_end=0.10, restart_after=None,
                    polish=False, polish_every=None)
        base.update(changes)
        return cls(**base)

    def mutation_rate(self, generation: int) -> float:
        """The mutation probability at ``generation`` (0-based)."""
        if self.mutation_schedule == "constant" or self.generations <= 1:
            return self.mutation_start
        frac = min(1.0, generation / (self.generations - 1))
        return self.mutation_start + (self.mutation_end - self.mutation_start) * frac

    def with_(self, **changes) -> "GAConfig":
        """A copy with some fields changed."""
        return replace(self, **changes)

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))
