"""A Pareto front of validated plans, and weighted-sum plans to compare.

:func:`solve_front` runs the multi-objective search
(:func:`planner.ga.search.front.evolve_front`), schedules every plan of its front
and validates it with the project's validator, as :func:`planner.api.solve`
does for one plan; a plan that fails is dropped, never reported.  The
values reported are the validated plan's: the scheduled makespan (it may
be shorter than the search's ordered rule), eq. 3's energy (independent of
the schedule) and a fluent objective's value in the validated final state.
A durative task's plans are at the snap walk's times, which the search
valued them by (an agent's steps in another order are another member of
the population, timed by the same walk: the reordering that once tightened
the plans of the ordered rule's schedule found nothing more on the case
study's fronts); the front is filtered for non-dominance once more on the
validated values.

:func:`weighted_points` runs ``--objective weighted`` searches for weight
pairs, each with the same seed and settings (reproducible), and reports
their best plans' values the same way: what the front is measured against
(bench/bench_pareto.py) and what ``--front-plot`` can draw beside it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np

from planner.api.solving import Loaded, solve
from planner.ga.search import pareto
from planner.ga.search.front import FrontResult, check_objectives, evolve_front
from planner.plans.plan import Plan
from planner.plans.schedule import plan_of
from planner.plans.validate import ValidationResult

if TYPE_CHECKING:
    from planner.ga import GAConfig

#: the weight pairs (w_time, w_energy) of ``--weighted-points`` without a value
DEFAULT_WEIGHTS = ((1.0, 0.0), (0.75, 0.25), (0.5, 0.5), (0.25, 0.75), (0.0, 1.0))


@dataclass(frozen=True)
class FrontPlan:
    """A validated plan of the front and its objective values (in the order
    of the objectives asked)."""

    plan: Plan
    validation: ValidationResult
    values: tuple[float, ...]


@dataclass(frozen=True)
class FrontOutcome:
    """The front: its valid plans sorted by the first objective (empty when
    none was found), the objectives' names, the search's result and seed."""

    plans: tuple[FrontPlan, ...]
    objectives: tuple[str, ...]
    search: "FrontResult"
    seed: int
    dropped: int = 0        # front plans the validator refused (never reported)

    @property
    def solved(self) -> bool:
        return bool(self.plans)


@dataclass(frozen=True)
class WeightedPoint:
    """The best plan of one weighted-sum run (``--objective weighted``)."""

    w_time: float
    w_energy: float
    values: tuple[float, ...] | None      # None: no valid plan
    seconds: float
    plan: Plan | None = None


def _values(loaded: "Loaded", names: tuple[str, ...], verdict: ValidationResult,
            energy: float) -> tuple[float, ...]:
    task = loaded.task
    out = []
    for n in names:
        if n == "makespan":
            out.append(float(verdict.makespan))
        elif n == "energy":
            out.append(float(energy))
        else:
            idx = [i for i, (f, _) in enumerate(task.fluents) if f == n]
            out.append(float(np.nan_to_num(verdict.final_state.values[idx]).sum()))
    return tuple(out)


def solve_front(loaded: "Loaded", config: "GAConfig", objectives: tuple[str, ...], *,
                seed: int = 0, callback=None, should_stop: Callable[[], bool] | None = None,
                max_plans: int | None = None) -> FrontOutcome:
    """Search the Pareto front of ``objectives`` on ``loaded``, then schedule
    and validate each of its plans (at most ``max_plans``, spread along the
    front by crowding distance; None: all).  Raises OptionError for bad
    objectives."""
    names = check_objectives(loaded.task, objectives)
    if loaded.task.num_actions == 0:
        return _without_actions(loaded, names, seed)
    result = evolve_front(loaded.task, names, config, rng=np.random.default_rng(seed),
                          callback=callback, should_stop=should_stop)
    members = list(result.members)
    if max_plans is not None and len(members) > max_plans:
        keep = pareto.thin(np.array([m.values for m in members]), max_plans)
        members = [members[i] for i in sorted(keep)]
    plans, dropped = [], 0
    for m in members:
        plan = plan_of(result.task, m.actions, m.step_agents, m.start, m.duration,
                       epsilon=config.epsilon)
        verdict = loaded.validate(plan)
        if not verdict.valid:
            dropped += 1
            continue
        energy = m.values[names.index("energy")] if "energy" in names else 0.0
        plans.append(FrontPlan(plan, verdict, _values(loaded, names, verdict, energy)))
    if plans:
        F = pareto.snap(np.array([p.values for p in plans]))
        keep = pareto.non_dominated(F)
        _, first = np.unique(F[keep], axis=0, return_index=True)
        idx = np.nonzero(keep)[0][np.sort(first)]
        idx = idx[np.lexsort(F[idx].T[::-1])]
        plans = [plans[i] for i in idx]
    return FrontOutcome(tuple(plans), names, result, seed, dropped)


def _without_actions(loaded: "Loaded", names: tuple[str, ...], seed: int) -> FrontOutcome:
    """The front of a task that grounds to no action, without a search (the
    genetic encoding needs at least one task gene, as for
    :func:`planner.api.solve`): the empty plan alone when the goal holds in
    the initial state, else no plan."""
    plan = Plan((), temporal=loaded.task.durative)
    verdict = loaded.validate(plan)
    plans = (FrontPlan(plan, verdict, _values(loaded, names, verdict, 0.0)),) \
        if verdict.valid else ()
    search = FrontResult(members=(), objectives=names, task=loaded.task, history=(),
                         generations=0, evaluations=0, seconds=0.0,
                         stop_reason="no actions to search")
    return FrontOutcome(plans, names, search, seed)


def weighted_points(loaded: "Loaded", config: "GAConfig", objectives: tuple[str, ...],
                    weights=DEFAULT_WEIGHTS, *, seed: int = 0) -> tuple[WeightedPoint, ...]:
    """One ``objective="weighted"`` run per (w_time, w_energy) pair, same
    ``config`` and ``seed``: the values of each run's validated best plan in
    the order of ``objectives``, and its wall time."""
    out = []
    for wt, we in weights:
        t = time.perf_counter()
        o = solve(loaded, config.with_(objective="weighted", w_time=wt, w_energy=we),
                  seed=seed)
        secs = time.perf_counter() - t
        vals = (_values(loaded, tuple(objectives), o.validation, o.evolution.energy)
                if o.solved else None)
        out.append(WeightedPoint(wt, we, vals, secs, o.plan))
    return tuple(out)


def comparison(front: np.ndarray, points: np.ndarray) -> dict:
    """The front against other points (e.g. weighted-sum plans): the
    hypervolume of each set and of each point alone, with a common
    reference point (10 % beyond the worst value of either set in each
    objective), and whether some front plan dominates or equals each
    point (no worse in every objective)."""
    front = np.asarray(front, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64).reshape(-1, front.shape[1])
    both = np.vstack([front, points])
    lo, hi = both.min(axis=0), both.max(axis=0)
    ref = hi + 0.1 * np.maximum(hi - lo, pareto.MIN_SPAN)
    # equal up to the last bits of a sum (pareto.snap) counts as equal
    sf, sp = pareto.snap(front), pareto.snap(points)
    covered = [bool((sf <= p).all(axis=1).any()) for p in sp]
    return {"reference": ref.tolist(),
            "front_hypervolume": pareto.hypervolume(front, ref),
            "points_hypervolume": pareto.hypervolume(points, ref),
            "point_hypervolumes": [pareto.hypervolume(p[None], ref) for p in points],
            "covered": covered}
