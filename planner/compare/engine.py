"""The genetic planner as a unified-planning engine.

Once registered, a unified-planning user calls it like any other planner::

    >>> from planner.compare.engine import register
    >>> register()                                   # doctest: +SKIP
    >>> from unified_planning.shortcuts import OneshotPlanner
    >>> with OneshotPlanner(name="genetic", params={"seed": 1}) as p:   # doctest: +SKIP
    ...     result = p.solve(problem, timeout=10)

and as an anytime planner, which yields each better valid plan as the
search finds it (status ``INTERMEDIATE``), then the final answer::

    >>> from unified_planning.shortcuts import AnytimePlanner
    >>> with AnytimePlanner(name="genetic", params={"seed": 1}) as p:  # doctest: +SKIP
    ...     for result in p.get_solutions(problem, timeout=10):
    ...         print(result.status, result.plan)

unified-planning 1.3 discovers engines only from its built-in table, from
``Factory.add_engine`` and from an ``up.ini`` file (section
``[engine genetic]`` with ``module_name: planner.compare.engine`` and
``class_name: GeneticPlanner``); it reads no package entry points.
:func:`register` is the one-line call.

How a problem is solved: it is written to PDDL with UP's ``PDDLWriter`` in a
temporary folder, parsed, grounded and searched by the project's own
pipeline (the same one ``planner solve`` runs), the best plan is checked by
the project's validator, and its steps are mapped back to the UP problem's
actions and objects through the writer's names (``get_item_named``), since
the writer renames what is not a valid PDDL name.
"""

from __future__ import annotations

import dataclasses
import queue
import tempfile
import threading
import time
import warnings
from pathlib import Path
from typing import IO, Any, Callable, Iterator, Optional

import unified_planning as up
from unified_planning.engines import Engine, LogLevel, LogMessage, PlanGenerationResult
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.engines.mixins import AnytimePlannerMixin, OneshotPlannerMixin
from unified_planning.engines.mixins.anytime_planner import AnytimeGuarantee
from unified_planning.io import PDDLWriter
from unified_planning.model import ProblemKind

from planner import api
from planner.compare.convert import plan_from_up, plan_to_up
from planner.plans.plan import Plan, PlanStep
from planner.plans.planfile import format_plan
from planner.errors import PlannerError, UnsupportedRequirementError
from planner.grounding.bounds import with_bounds
from planner.pddl.event import read_event

ENGINE_NAME = "genetic"

#: features of UP's ProblemKind the pipeline handles (checked by the tests
#: against our parser and grounder).  Conditional effects are searched as
#: action variants (planner.grounding.conditional); timed effects are PDDL 2.2's
#: timed initial literals (planner.ga.sim.kernel22; with durative actions and
#: without numeric fluents: supports() narrows the kind).  Left out
#: on purpose: object fluents, timed goals, intermediate conditions,
#: processes/events, self-overlap, trajectory constraints, oversubscription,
#: hierarchical and multi-agent problem classes.  Numeric expressions must
#: be linear (a product needs a constant or static side): a problem of the
#: GENERAL_NUMERIC_PLANNING kind that is not is refused when grounded, with
#: status UNSUPPORTED_PROBLEM.
SUPPORTED_FEATURES: dict[str, tuple[str, ...]] = {
    "PROBLEM_CLASS": ("ACTION_BASED",),
    "PROBLEM_TYPE": ("SIMPLE_NUMERIC_PLANNING", "GENERAL_NUMERIC_PLANNING"),
    "TIME": ("CONTINUOUS_TIME", "DURATION_INEQUALITIES", "TIMED_EFFECTS"),
    "EXPRESSION_DURATION": ("STATIC_FLUENTS_IN_DURATIONS", "FLUENTS_IN_DURATIONS",
                            "INT_TYPE_DURATIONS", "REAL_TYPE_DURATIONS"),
    "CONDITIONS_KIND": ("NEGATIVE_CONDITIONS", "DISJUNCTIVE_CONDITIONS", "EQUALITIES",
                        "EXISTENTIAL_CONDITIONS", "UNIVERSAL_CONDITIONS"),
    "EFFECTS_KIND": ("CONDITIONAL_EFFECTS", "INCREASE_EFFECTS", "DECREASE_EFFECTS",
                     "STATIC_FLUENTS_IN_NUMERIC_ASSIGNMENTS", "FLUENTS_IN_NUMERIC_ASSIGNMENTS",
                     "FORALL_EFFECTS"),
    "TYPING": ("FLAT_TYPING", "HIERARCHICAL_TYPING"),
    "FLUENTS_TYPE": ("INT_FLUENTS", "REAL_FLUENTS"),
    "QUALITY_METRICS": ("ACTIONS_COST", "FINAL_VALUE", "MAKESPAN", "PLAN_LENGTH"),
    "ACTIONS_COST_KIND": ("STATIC_FLUENTS_IN_ACTIONS_COST", "FLUENTS_IN_ACTIONS_COST",
                          "INT_NUMBERS_IN_ACTIONS_COST", "REAL_NUMBERS_IN_ACTIONS_COST"),
    "INITIAL_STATE": ("UNDEFINED_INITIAL_NUMERIC",),
    # a bound is an invariant of every state: passed alongside the PDDL
    # (which cannot write it) into the grounded task (_bounds)
    "NUMBERS": ("BOUNDED_TYPES",),
}


def _supported_kind() -> ProblemKind:
    kind = ProblemKind(version=2)
    for group, features in SUPPORTED_FEATURES.items():
        setter = getattr(kind, "set_" + group.lower())
        for f in features:
            setter(f)
    return kind


_KIND = _supported_kind()


#: a durative action always sets one of these (UP's update_action_duration)
_DURATIVE = frozenset({"INT_TYPE_DURATIONS", "REAL_TYPE_DURATIONS"})
_NUMERIC_FLUENTS = frozenset({"INT_FLUENTS", "REAL_FLUENTS"})


def _timed_effects_searchable(problem_kind: ProblemKind) -> bool:
    """Whether the timed effects of a problem of this kind (if any) are ones
    the search and the validator run: timed literals, with durative actions.

    A timed effect is searched as a PDDL 2.2 timed initial literal, which
    sets a fact; a timed value of a numeric fluent (UP's writer then names
    ``:timed-initial-effects``) is neither searched nor validated, and timed
    literals without durative actions have no clock in the search
    (:func:`planner.api.search_support`).  UP's kind has one TIMED_EFFECTS
    feature for both, so a kind with numeric fluents is refused too: the
    factory then picks another engine rather than one that answers
    UNSUPPORTED_PROBLEM (``skip_checks`` lets a user try such a problem)."""
    features = set(problem_kind.features)
    if "TIMED_EFFECTS" not in features:
        return True
    return bool(features & _DURATIVE) and not features & _NUMERIC_FLUENTS


def unsupported_features(problem_kind: ProblemKind, supported: ProblemKind) -> list[str]:
    """The features of ``problem_kind`` that ``supported`` lacks, sorted; for
    timed effects that the search cannot run (:func:`_timed_effects_searchable`),
    TIMED_EFFECTS with what it comes with."""
    missing = set(problem_kind.features) - set(supported.features)
    if not _timed_effects_searchable(problem_kind):
        features = set(problem_kind.features)
        missing.add("TIMED_EFFECTS (with numeric fluents)" if features & _NUMERIC_FLUENTS
                    else "TIMED_EFFECTS (without durative actions)")
    return sorted(missing)


class GeneticPlanner(Engine, OneshotPlannerMixin, AnytimePlannerMixin):
    """The project's genetic planner behind UP's OneshotPlanner and
    AnytimePlanner interfaces.

    Parameters (``OneshotPlanner(name="genetic", params={...})``)
    ----------
    seed: int, the random seed (default 0): the same seed gives the same plan.
    Any other key is a field of :class:`planner.ga.GAConfig` (``population``,
    ``generations``, ``objective``, ``patience``, ...).  ``solve(timeout=S)``
    and ``get_solutions(timeout=S)`` stop the search so that the answer
    comes about ``S`` seconds after the call (grounding included; the
    first run's compile of the kernel cannot be cut short); ``solve`` with
    a timeout sets ``extend="plan"`` (the search goes on past its
    generations until it finds a plan, not on to improve it) unless
    ``extend`` is given, while ``get_solutions`` spends the time improving.

    ``get_solutions`` yields a result of status ``INTERMEDIATE`` for each
    valid plan better than the last (the throttle of
    :mod:`planner.api.anytime`: the first at once), then the final result, as
    ``solve`` would return it; closing the iterator early stops the search
    at the end of its generation.  Each plan is checked by the project's
    validator first; the quality guarantee is INCREASING_QUALITY (by the
    planner's cost: the makespan or metric it minimises).

    An engine keeps the last problem's loaded (grounded) task, keyed by the
    problem's PDDL text (:func:`_load_up`): asked again about the same
    problem, ``solve`` and ``replan`` do not load it again.
    """

    def __init__(self, seed: int = 0, **options: Any) -> None:
        Engine.__init__(self)
        OneshotPlannerMixin.__init__(self)
        AnytimePlannerMixin.__init__(self)
        from planner.ga import GAConfig   # numba: when an engine is made, not registered

        unknown = sorted(set(options) - set(GAConfig.field_names()))
        if unknown:
            raise up.exceptions.UPUsageError(
                f"unknown parameter(s) {', '.join(unknown)} for the genetic planner; "
                f"known: seed, {', '.join(GAConfig.field_names())}")
        self._seed = int(seed)
        self._options = dict(options)
        self._config = GAConfig(**options)
        #: the last problem's loaded task, keyed by its PDDL text (_load_up)
        self._kept: list = []

    @property
    def name(self) -> str:
        return ENGINE_NAME

    @staticmethod
    def supported_kind() -> ProblemKind:
        return _KIND

    @staticmethod
    def supports(problem_kind: ProblemKind) -> bool:
        return problem_kind <= _KIND and _timed_effects_searchable(problem_kind)

    @staticmethod
    def ensures(anytime_guarantee: AnytimeGuarantee) -> bool:
        return anytime_guarantee == AnytimeGuarantee.INCREASING_QUALITY

    def _solve(self, problem: "up.model.AbstractProblem",
               heuristic: Optional[Callable[["up.model.state.State"], Optional[float]]] = None,
               timeout: Optional[float] = None,
               output_stream: Optional[IO[str]] = None) -> PlanGenerationResult:
        if heuristic is not None:
            warnings.warn("the genetic planner does not use a heuristic; ignored", UserWarning)
        return self._run(problem, timeout, output_stream)

    def _get_solutions(self, problem: "up.model.AbstractProblem",
                       timeout: Optional[float] = None,
                       output_stream: Optional[IO[str]] = None
                       ) -> Iterator[PlanGenerationResult]:
        """The search runs in a thread; its valid plans come through a queue."""
        results: queue.Queue = queue.Queue()
        stop = threading.Event()
        final: list[PlanGenerationResult] = []

        def work() -> None:
            try:
                final.append(self._run(problem, timeout, output_stream, on_result=results.put,
                                       should_stop=stop.is_set))
            except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
                final.append(exc)   # type: ignore[arg-type]
            finally:
                results.put(None)

        thread = threading.Thread(target=work, name="genetic-anytime", daemon=True)
        thread.start()
        try:
            while (item := results.get()) is not None:
                yield item
            thread.join()
            if isinstance(final[0], BaseException):
                raise final[0]
            yield final[0]
        finally:
            stop.set()
            thread.join()

    def _run(self, problem: "up.model.AbstractProblem", timeout: Optional[float],
             output_stream: Optional[IO[str]],
             on_result: Callable[[PlanGenerationResult], None] | None = None,
             should_stop: Callable[[], bool] | None = None) -> PlanGenerationResult:
        """Solve ``problem`` (``solve`` and ``get_solutions``); ``on_result``
        receives an INTERMEDIATE result for each better valid plan."""
        if output_stream is not None:
            warnings.warn("the genetic planner writes no output stream; ignored", UserWarning)
        started = time.monotonic()
        timed_value = _timed_value(problem)
        if timed_value is not None:
            return self._result(Status.UNSUPPORTED_PROBLEM, timed_value)
        try:
            writer, loaded = _load_up(problem, self._kept)
        except UnsupportedRequirementError as err:
            return self._result(Status.UNSUPPORTED_PROBLEM, str(err))
        except PlannerError as err:
            # the grounder's refusals (non-linear expressions, limits)
            return self._result(Status.UNSUPPORTED_PROBLEM, err.render())
        config = self._config
        deadline = None
        if timeout is not None:
            deadline = started + float(timeout)
            if time.monotonic() >= deadline:
                return self._result(Status.TIMEOUT, "the time ran out while grounding")
            if on_result is None:
                # a one-shot answer: the time is a bound, not a budget to
                # spend improving a plan (unless the caller chose ``extend``)
                config = config.with_(extend=self._options.get("extend", "plan"))
        lookup = _lookup(writer, problem)
        on_plan = None
        if on_result is not None:
            def on_plan(improvement) -> None:
                metrics = {"seconds": f"{improvement.seconds:.3f}",
                           "generation": str(improvement.generation),
                           "cost": repr(improvement.cost)}
                on_result(PlanGenerationResult(
                    Status.INTERMEDIATE, plan_to_up(improvement.plan, lookup, problem),
                    self.name, metrics=metrics))
        outcome = api.solve(loaded, config, seed=self._seed, on_plan=on_plan,
                            should_stop=should_stop, deadline=deadline, started=started)
        ev = outcome.evolution
        metrics = {"generations": str(ev.generations), "evaluations": str(ev.evaluations),
                   "cost": repr(outcome.cost), "seconds": f"{time.monotonic() - started:.3f}",
                   "stop_reason": ev.stop_reason}
        if not outcome.solved:
            status = Status.TIMEOUT if ev.stop_reason == "time limit" else \
                Status.UNSOLVABLE_INCOMPLETELY
            return self._result(status, f"no valid plan found: {outcome.validation.message}",
                                metrics)
        up_plan = plan_to_up(outcome.plan, lookup, problem)
        return PlanGenerationResult(Status.SOLVED_SATISFICING, up_plan, self.name,
                                    metrics=metrics)

    def replan(self, problem: "up.model.AbstractProblem", plan: Any, at: float, *,
               event: "str | Path | None" = None, abort_running: bool = False,
               timeout: Optional[float] = None) -> PlanGenerationResult:
        """Re-plan ``plan`` (a UP ``TimeTriggeredPlan`` of ``problem``) at time
        ``at``, after the changes of ``event`` (an event file, see
        :mod:`planner.pddl.event`): :func:`planner.api.replanning.replan` on the
        problem as PDDL.  The result's plan counts its times from ``at``
        (0 = the re-planning time); its metrics say ``unchanged`` (the rest
        of the old plan was still valid, returned without a search),
        ``first_plan_seconds`` and ``state_pddl`` (the state at ``at`` as a
        PDDL problem, to check the plan against).  Objects that the event
        adds are not in ``problem``: a plan that uses them is returned as
        the state's (status SOLVED_SATISFICING, plan None, metrics say so).

        The engine keeps the last problem's loaded task (keyed by its PDDL
        text, so a changed problem is loaded anew): a second re-plan of the
        same problem restates or extends that task instead of grounding
        again, and reuses its kernel arrays, as :func:`planner.api.replan`
        does for one loaded problem."""
        try:
            writer, loaded = _load_up(problem, self._kept)
        except PlannerError as err:
            return self._result(Status.UNSUPPORTED_PROBLEM, err.render())
        names = {}
        for item in list(problem.actions) + list(problem.all_objects):
            try:
                names[item.name.lower()] = writer.get_pddl_name(item).lower()
            except up.exceptions.UPException:
                continue
        ours = plan_from_up(plan)
        ours = Plan(tuple(_renamed(s, names) for s in ours.steps), temporal=ours.temporal)
        config = self._config if timeout is None else self._config.with_(time_limit=timeout)
        outcome = api.replan(loaded, ours, at, event=read_event(event) if event else None,
                             abort_running=abort_running, config=config, seed=self._seed)
        metrics = {"unchanged": str(outcome.unchanged), "seconds": f"{outcome.seconds:.3f}",
                   "first_plan_seconds": f"{outcome.first_plan_seconds or 0.0:.3f}",
                   "state_pddl": outcome.state_text}
        if not outcome.solved:
            return self._result(Status.UNSOLVABLE_INCOMPLETELY,
                                f"no valid plan found: {outcome.validation.message}", metrics)
        try:
            up_plan = plan_to_up(outcome.plan, _lookup(writer, problem), problem)
        except KeyError as err:
            metrics["plan_pddl"] = format_plan(outcome.plan)
            return self._result(Status.SOLVED_SATISFICING,
                                f"the new plan uses {err}, which the event added: see "
                                "metrics['plan_pddl']", metrics)
        return PlanGenerationResult(Status.SOLVED_SATISFICING, up_plan, self.name,
                                    metrics=metrics)

    def _result(self, status: Status, message: str,
                metrics: dict[str, str] | None = None) -> PlanGenerationResult:
        return PlanGenerationResult(status, None, self.name, metrics=metrics,
                                    log_messages=[LogMessage(LogLevel.INFO, message)])


def _load_up(problem: Any, kept: list | None = None) -> tuple[Any, Any]:
    """A UP problem through our own loader: written as PDDL by UP's writer
    (whose names map our plans back to UP objects) and read back.  Returns
    the writer and the loaded task; raises PlannerError as the loader does.

    ``kept`` (an engine's, ``[key, loaded]`` or empty): the loaded task of
    the last problem, reused when the problem writes to the same PDDL text
    (so a second re-plan starts from the same task: restated, its kernel
    arrays kept, :mod:`planner.grounding.restate`).  The key is the text, not
    the UP object, which can change in place; the writer is always this
    call's, so plans map back to this problem's objects."""
    writer = PDDLWriter(problem)
    key = (writer.get_domain(), writer.get_problem())
    if kept and kept[0] == key:
        return writer, kept[1]
    with tempfile.TemporaryDirectory(prefix="genetic-up-") as tmp:
        dom, prob = Path(tmp) / "domain.pddl", Path(tmp) / "problem.pddl"
        dom.write_text(key[0])
        prob.write_text(key[1])
        loaded = api.load(dom, prob)
    bounds = _bounds(problem, writer)
    if bounds:
        loaded = dataclasses.replace(loaded, task=with_bounds(loaded.task, bounds))
    if kept is not None:
        kept[:] = [key, loaded]
    return writer, loaded

def _bounds(problem: Any, writer: Any) -> dict[str, tuple[float | None, float | None]]:
    """The bounds of the problem's bounded numeric fluents (``IntType(0, 10)``),
    by the lower-case function name the writer gave them: the PDDL it
    writes drops them."""
    out: dict[str, tuple[float | None, float | None]] = {}
    for f in problem.fluents:
        t = f.type
        if not (t.is_int_type() or t.is_real_type()):
            continue
        lo, hi = t.lower_bound, t.upper_bound
        if lo is None and hi is None:
            continue
        out[writer.get_pddl_name(f).lower()] = (None if lo is None else float(lo),
                                                None if hi is None else float(hi))
    return out


def _timed_value(problem: Any) -> str | None:
    """Why a timed effect of ``problem`` cannot be searched (a value of a
    numeric fluent at a time: PDDL 2.2 has timed literals only), or None."""
    for timing, effects in getattr(problem, "timed_effects", {}).items():
        for e in effects:
            if not e.fluent.type.is_bool_type():
                return (f"the timed effect {e} at {timing} sets a numeric fluent: the "
                        "genetic search and its validator have timed literals (facts) only")
    return None


def _renamed(step: PlanStep, names: dict[str, str]) -> PlanStep:
    """A step of a UP plan with the PDDL writer's names."""
    return dataclasses.replace(step, name=names.get(step.name, step.name),
                               args=tuple(names.get(a, a) for a in step.args))


def _lookup(writer: Any, problem: Any) -> Callable[[str], Any]:
    """Name -> UP action or object, for the lower-case names of our plans.

    The writer's own ``get_item_named`` answers for the names it wrote; our
    parser lowercases names, so a mixed-case name is found through
    ``get_pddl_name`` of every action and object instead.
    """
    lower: dict[str, Any] = {}
    for item in list(problem.actions) + list(problem.all_objects):
        try:
            lower[writer.get_pddl_name(item).lower()] = item
        except up.exceptions.UPException:
            continue

    def lookup(name: str) -> Any:
        try:
            return writer.get_item_named(name)
        except up.exceptions.UPException:
            return lower[name]

    return lookup


def register(environment: Any = None) -> None:
    """Make ``OneshotPlanner(name="genetic")`` available in a UP environment.

    ``environment`` defaults to UP's global one.  Calling it twice is harmless.
    """
    env = environment if environment is not None else up.environment.get_environment()
    if ENGINE_NAME not in env.factory.engines:
        env.factory.add_engine(ENGINE_NAME, __name__, "GeneticPlanner")
