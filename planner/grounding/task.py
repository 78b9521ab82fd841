"""The grounded task: what the search and the validator work on.

A :class:`GroundTask` is the lifted model with every variable replaced by
objects, static predicates and functions folded away, quantifiers and
disjunctions expanded, and every fact and numeric fluent numbered.  Facts and
fluents are identified by their index, never by their name; names are for
display.

Conventions
-----------
- ``F`` facts, ``N`` numeric fluents, ``A`` grounded actions.
- Every condition is a conjunction (:class:`Condition`).  A schema whose
  condition is disjunctive grounds into several *variants*: grounded actions
  with the same ``name`` and ``args`` and different conditions.  A plan step
  is applicable when any of its variants is.
- A numeric expression is linear (:class:`LinearExpr`) over the fluents, the
  action's ``?duration`` (index ``DURATION``) and, in metrics only,
  ``total-time`` (index ``TOTAL_TIME``).  Static functions are folded into
  the coefficients.
- An instantaneous action has its condition in ``start`` and its effect in
  ``start_effect``; ``overall``, ``end`` and ``end_effect`` are empty and
  ``durative`` is False.  A durative action uses all five.
- Undefined numeric fluents are NaN.  A comparison involving NaN is false.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

DURATION = -1     # LinearExpr index that stands for ?duration
TOTAL_TIME = -2   # LinearExpr index that stands for total-time (metrics only)

def readonly(a: np.ndarray) -> np.ndarray:
    """``a``, made read-only: a task's arrays are shared, never changed."""
    a.setflags(write=False)
    return a


EMPTY_INDEX = np.zeros(0, dtype=np.int32)   # shared by every empty fact set
_EMPTY_F = np.zeros(0, dtype=np.float64)


@dataclass(frozen=True, eq=False, slots=True)
class LinearExpr:
    """``const + sum(coef[i] * x[index[i]])``.

    index: int32[k], fluent indices (or DURATION / TOTAL_TIME).
    coef: float64[k].
    """

    index: np.ndarray = field(default_factory=lambda: EMPTY_INDEX)
    coef: np.ndarray = field(default_factory=lambda: _EMPTY_F)
    const: float = 0.0

    def is_constant(self) -> bool:
        return len(self.index) == 0


Comparator = Literal[">=", ">", "<=", "<", "="]


@dataclass(frozen=True, eq=False, slots=True)
class NumericCondition:
    """``expr op 0``; e.g. ``(>= (fuel s) 5)`` becomes ``fuel[s] - 5 >= 0``.

    ``text`` is the grounded source form, for explanations.
    """

    expr: LinearExpr
    op: Comparator
    text: str = ""


@dataclass(frozen=True, eq=False, slots=True)
class Condition:
    """A conjunction: every fact in ``pos`` true, every fact in ``neg`` false,
    every numeric condition satisfied.  pos, neg: int32[k] fact indices."""

    pos: np.ndarray = field(default_factory=lambda: EMPTY_INDEX)
    neg: np.ndarray = field(default_factory=lambda: EMPTY_INDEX)
    numeric: tuple[NumericCondition, ...] = ()

    def is_empty(self) -> bool:
        return len(self.pos) == 0 and len(self.neg) == 0 and not self.numeric


NumericOp = Literal["assign", "increase", "decrease", "scale-up", "scale-down"]


@dataclass(frozen=True, eq=False, slots=True)
class NumericEffect:
    """``(op fluent value)``; ``value`` is evaluated in the state before the
    happening, as PDDL 2.1 requires."""

    fluent: int
    op: NumericOp
    value: LinearExpr
    text: str = ""


@dataclass(frozen=True, eq=False, slots=True)
class ConditionalEffect:
    """``(when condition effect)`` after grounding.

    The effect happens when any of the ``condition`` alternatives (a DNF,
    usually a single conjunction) holds in the state before the happening.
    ``effect`` has no nested conditional effects.
    """

    condition: tuple[Condition, ...]
    effect: "Effect"


@dataclass(frozen=True, eq=False, slots=True)
class Effect:
    """add, delete: int32[k] fact indices.  When a fact is both added and
    deleted by one happening, the add wins (PDDL semantics)."""

    add: np.ndarray = field(default_factory=lambda: EMPTY_INDEX)
    delete: np.ndarray = field(default_factory=lambda: EMPTY_INDEX)
    numeric: tuple[NumericEffect, ...] = ()
    conditional: tuple[ConditionalEffect, ...] = ()

    def is_empty(self) -> bool:
        return (len(self.add) == 0 and len(self.delete) == 0 and not self.numeric
                and not self.conditional)


@dataclass(frozen=True, eq=False, slots=True)
class DurationConstraint:
    """``?duration op value``, value evaluated in the state at the start."""

    op: Literal["=", "<=", ">="]
    value: LinearExpr


@dataclass(frozen=True, eq=False, slots=True)
class GroundAction:
    """One grounded action (or one variant of it, see the module docstring).

    ``name`` is the schema name and ``args`` the object names, as a plan
    writes them: ``(name arg1 arg2)``.  ``schema`` indexes
    ``GroundTask.schemas``.
    """

    name: str
    args: tuple[str, ...]
    schema: int
    durative: bool
    start: Condition
    overall: Condition
    end: Condition
    start_effect: Effect
    end_effect: Effect
    duration: tuple[DurationConstraint, ...] = ()

    @property
    def label(self) -> str:
        return "(" + " ".join((self.name,) + self.args) + ")"


@dataclass(frozen=True, eq=False)
class Metric:
    sense: Literal["minimize", "maximize"]
    expr: LinearExpr  # may use TOTAL_TIME
    text: str = ""


@dataclass(frozen=True, eq=False)
class TimedLiterals:
    """PDDL 2.2 timed initial literals, as events sorted by time.

    At ``time[k]`` fact ``fact[k]`` becomes true (``add[k]``) or false,
    whatever the plan does; events at one time keep the file's order (they
    happen together, as one happening, see ``plans/validate.py``).  Adds of
    timed facts count as reachable when grounding; a delete of a fact that
    can never be true is dropped.

    time: float64[K] ascending; fact: int32[K]; add: bool[K].
    text: tuple[str], K entries, ``(at 10 (not (p a)))`` for messages.
    """

    time: np.ndarray
    fact: np.ndarray
    add: np.ndarray
    text: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.time)


@dataclass(frozen=True, eq=False)
class FluentBounds:
    """Bounds that numeric fluents must keep in every state of a plan: an
    invariant, not a condition of one action.  PDDL has no bounded numbers;
    unified-planning's ``IntType(0, 10)`` and ``RealType(0, 1)`` have, and
    its PDDL writer drops them, so they come alongside the files
    (:func:`planner.grounding.bounds.with_bounds`).

    fluent: int32[B] fluent ids, ascending, each once.
    lower, upper: float64[B], inclusive; -inf / inf where a side is open.
    functions: the bounds by function name, as given (``(name, lower,
        upper)``, None for an open side): what a task grounded again (a
        re-plan's state) is bounded by.
    """

    fluent: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    functions: tuple[tuple[str, float | None, float | None], ...] = ()

    def __len__(self) -> int:
        return len(self.fluent)


@dataclass(frozen=True, eq=False)
class GroundConstraint:
    """One state-trajectory constraint (PDDL 3) after grounding: a
    ``forall`` around it expanded, its formulas as DNFs.

    op: the operator, as written ("always", "within", "sometime-before"...).
    formulas: per formula of the operator (one or two, in the order
        written) its alternatives, a DNF (an empty tuple is false).
    times: the operator's numbers (``within``/``hold-after``/``always-within``
        one, ``hold-during`` two).
    text: the ground constraint, ``(always (not (stacks-in-use n1)))``.
    preference: the name of the preference it belongs to, None when hard.
    source: where it is written, ``instance-1.pddl:38``.
    """

    op: str
    formulas: tuple[tuple[Condition, ...], ...]
    times: tuple[float, ...]
    text: str
    preference: str | None = None
    source: str = ""


@dataclass(frozen=True, eq=False)
class GroundRule:
    """One grounded :derived rule (one disjunct of its body): ``head`` holds
    when ``body`` does.  ``source`` indexes ``Domain.derived`` (the lifted
    rule), ``binding`` the values of its head's variables (and of nothing
    else: an ``exists`` in a body grounds into alternatives)."""

    head: int
    body: Condition
    stratum: int
    source: int
    binding: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class DerivedRules:
    """PDDL 2.2 derived predicates, grounded, as arrays a kernel can run.

    The derived facts of a state are the least fixpoint of the rules over
    its other facts, computed stratum by stratum (a stratum reads lower
    strata negatively and itself only positively); see
    :func:`planner.grounding.derived.close` for the reference.

    Attributes
    ----------
    rules: tuple[GroundRule], R entries, sorted by (stratum, head).
    head: int32[R], the fact each rule makes true.
    strata: int32[S + 1]; the rules of stratum s are ``strata[s]:strata[s+1]``.
    pos_start, neg_start: int32[R + 1], CSR offsets into pos / neg.
    pos, neg: int32[*], the facts rule r needs true:
        ``pos[pos_start[r]:pos_start[r + 1]]`` (neg: false).
    numeric: bool[R], rule r also has numeric conditions (``rules[r].body``).
    derived: bool[F], which facts are derived (set only by rules: a state's
        value for them is recomputed after every happening).
    sources: tuple[str], per lifted rule (``GroundRule.source``) where it is
        written, ``domain.pddl:12``, for explanations.
    """

    rules: tuple[GroundRule, ...]
    head: np.ndarray
    strata: np.ndarray
    pos_start: np.ndarray
    pos: np.ndarray
    neg_start: np.ndarray
    neg: np.ndarray
    numeric: np.ndarray
    derived: np.ndarray
    sources: tuple[str, ...] = ()

    def __len__(self) -> int:
        return len(self.rules)


PreferenceKind = Literal["goal", "precondition", "trajectory"]

#: the function of the counter fluents ``(is-violated name)``; a hyphenated
#: keyword of PDDL 3, so no domain's own function can be named so
VIOLATED = "is-violated"


@dataclass(frozen=True, eq=False)
class GroundPreference:
    """One ground instance of a PDDL 3 preference (one binding of the
    ``forall`` around it, and for a precondition preference one grounded
    action): the unit VAL counts in ``(is-violated name)``.

    ``kind`` says where it is checked: ``goal`` on the final state,
    ``precondition`` each time its action is applied (``when``: the time
    point of a durative action's condition, None for an instantaneous
    action), ``trajectory`` over the plan's states (PDDL 3 constraints used
    as preferences).  ``condition`` is the ground GD as a DNF (empty: it
    never holds).  ``counter`` is the fluent ``(is-violated name)`` that
    each violation increases (-1 for an anonymous preference, which no
    metric names); ``binding`` the values of its ``forall`` variables and
    ``text`` its ground source form, for messages.
    """

    name: str
    kind: PreferenceKind
    condition: tuple[Condition, ...]
    counter: int
    binding: tuple[str, ...] = ()
    text: str = ""
    when: str | None = None
    action: str = ""        # the ground action's label, for a precondition preference


@dataclass(frozen=True, eq=False)
class Preferences:
    """The PDDL 3 preferences of a task, grounded.

    Each named preference has a counter fluent ``(is-violated name)``
    (initially 0) in the task's fluents, and the metric reads those
    fluents: ``(* 2 (is-violated p))`` is a linear term like any other.
    Precondition preferences are compiled into the actions' effects as
    ``(when (not GD) (increase (is-violated p) 1))`` (read before the
    happening, as the precondition is), so the validator and the search
    count them by applying effects; goal and trajectory preferences are
    counted once the plan has ended (:func:`planner.grounding.preferences.add_final_violations`)
    and added to the counters before the metric is evaluated.  A durative
    action's ``over all`` preferences are counted on the plan's trajectory
    too (:func:`planner.grounding.preferences.during_violations`).

    names: tuple[str], every declared name, sorted.
    counter: int32[len(names)], the fluent id of each name's counter.
    goal, precondition, trajectory: the ground instances of each kind.
    during: the ``over all`` preferences' ground instances, one per ground
        action (``action``, its label) and binding of a ``forall`` around it.
    """

    names: tuple[str, ...]
    counter: np.ndarray
    goal: tuple[GroundPreference, ...] = ()
    precondition: tuple[GroundPreference, ...] = ()
    trajectory: tuple[GroundPreference, ...] = ()
    during: tuple[GroundPreference, ...] = ()

    def counter_of(self, name: str) -> int:
        """The fluent id of ``(is-violated name)``."""
        return int(self.counter[self.names.index(name)])


class ActionTables:
    """The tables derived from one actions tuple, built on first use and
    kept as long as the tuple lives (:class:`Actions` owns one).

    Every task holding the tuple reads the same tables: a task restated
    with another state (:mod:`planner.grounding.restate`) keeps its actions
    tuple, so the validator's index, the commuting fluents, the relaxed
    reachability data and what a re-plan keeps are built once per actions.
    Each builder fills its own slot (named where it is built); :meth:`clear`
    frees them all.

    index: (name, args) -> action numbers (:meth:`GroundTask.action_index`).
    commuting: the commuting fluents (:func:`planner.grounding.interference.commuting_fluents`).
    relaxed: per action its relaxed preconditions and adds
        (:func:`planner.grounding.restate.relaxed_reachable`).
    replan: None, or a dict for what re-plans reuse (the kernel's arrays, the
        scheduler's data: :func:`planner.grounding.restate.shared`), made by
        :func:`planner.grounding.restate.keep_for_replans`.
    grown: the last extension of a task with these actions
        (:mod:`planner.grounding.extend`): (what decides it, the task).
    """

    __slots__ = ("index", "commuting", "relaxed", "replan", "grown")

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        """Forget every table (the next use builds it again)."""
        self.index: dict | None = None
        self.commuting: frozenset[int] | None = None
        self.relaxed: object | None = None
        self.replan: dict | None = None
        self.grown: tuple | None = None


class Actions(tuple):
    """A task's actions (a tuple of :class:`GroundAction`) with their
    :class:`ActionTables` in ``tables``.  The grounder builds one; a plain
    tuple works too, its tables built again at each use."""

    tables: ActionTables

    def __new__(cls, actions=()) -> "Actions":
        self = super().__new__(cls, actions)
        self.tables = ActionTables()
        return self

    def __reduce__(self):
        return (Actions, (tuple(self),))      # the tables are not copied


def tables_of(task: "GroundTask") -> ActionTables:
    """The tables of ``task``'s actions (fresh ones, not kept, when its
    actions are a plain tuple)."""
    actions = task.actions
    return actions.tables if isinstance(actions, Actions) else ActionTables()


@dataclass(frozen=True, eq=False)
class GroundTask:
    """The grounded planning task.

    Attributes
    ----------
    facts: tuple[(predicate, args)], F entries, sorted; index = fact id.
    fluents: tuple[(function, args)], N entries, sorted; index = fluent id.
    init: bool[F], the initial truth of every fact.
    init_values: float64[N], initial fluent values (NaN if undefined).
    goal: tuple[Condition, ...], the goal as a DNF (usually one conjunction).
    actions: tuple[GroundAction, ...], A entries, sorted by (name, args).
    objects: tuple[(name, types)], every object and constant with every type
        it belongs to (its declared type and all ancestors, "object" included).
    schemas: tuple[str, ...], the action schema names, in domain order.
    schema_parameters: tuple[tuple[(var, types)], ...], per schema.
    metric: the problem's :metric, or None.
    durative: True when the domain has durative actions.
    domain_name, problem_name: for messages and plan headers.
    static_facts: tuple[str, ...], display names of the static facts that
        were true initially and folded away (for explanations).
    timed: the timed initial literals (PDDL 2.2), or None when there are none.
    derived: the grounded derived-predicate rules (PDDL 2.2), or None. With
        rules, ``init`` holds the derived facts of the initial state too, and
        no action adds or deletes a derived fact.
    bounds: the bounds fluents keep in every state (unified-planning's
        bounded types), or None: no PDDL file has them.
    constraints: the PDDL 3 state-trajectory constraints of the domain and
        the problem, grounded (hard ones and preferences), in file order;
        those true of every trajectory are left out.
    preferences: the PDDL 3 preferences (:class:`Preferences`), or None.
    """

    domain_name: str
    problem_name: str
    facts: tuple[tuple[str, tuple[str, ...]], ...]
    fluents: tuple[tuple[str, tuple[str, ...]], ...]
    init: np.ndarray
    init_values: np.ndarray
    goal: tuple[Condition, ...]
    actions: tuple[GroundAction, ...]
    objects: tuple[tuple[str, tuple[str, ...]], ...]
    schemas: tuple[str, ...]
    schema_parameters: tuple[tuple[tuple[str, tuple[str, ...]], ...], ...]
    metric: Metric | None = None
    durative: bool = False
    static_facts: tuple[str, ...] = ()
    timed: TimedLiterals | None = None
    derived: DerivedRules | None = None
    bounds: FluentBounds | None = None
    constraints: tuple[GroundConstraint, ...] = ()
    preferences: Preferences | None = None

    # ---------------------------------------------------------------- names
    def fact_name(self, i: int) -> str:
        pred, args = self.facts[i]
        return "(" + " ".join((pred,) + args) + ")"

    def fluent_name(self, i: int) -> str:
        fn, args = self.fluents[i]
        return "(" + " ".join((fn,) + args) + ")"

    def action_index(self) -> dict[tuple[str, tuple[str, ...]], tuple[int, ...]]:
        """(name, args) -> indices of its variants; names lower-case.

        Built once per actions tuple (:class:`ActionTables`: the validator,
        the scheduler and a re-plan's execution each ask).  Do not change
        the dict."""
        tables = tables_of(self)
        if tables.index is None:
            table: dict[tuple[str, tuple[str, ...]], list[int]] = {}
            for i, a in enumerate(self.actions):
                table.setdefault((a.name, a.args), []).append(i)
            tables.index = {k: tuple(v) for k, v in table.items()}
        return tables.index

    @property
    def num_facts(self) -> int:
        return len(self.facts)

    @property
    def num_fluents(self) -> int:
        return len(self.fluents)

    @property
    def num_actions(self) -> int:
        return len(self.actions)


# ------------------------------------------------------- bulk constructors
# A frozen dataclass's __init__ sets each field through object.__setattr__,
# too slow for the hundreds of thousands of objects of a large task (see
# docs/tuning.md#grounding-measurements).  Grounding in bulk
# (grounding/bulk.py) builds its objects with these instead: they fill the
# same fields, in the same order, through the slots' own setters
# (tests/grounding/test_bulk.py checks that they stay in step with the
# classes); the objects stay frozen.  The per-action classes have slots, no
# ``__dict__`` per object (its memory on a large task: the same section).
_new = object.__new__


def _setters(cls: type) -> tuple:
    return tuple(getattr(cls, name).__set__ for name in cls.__dataclass_fields__)


_CONDITION = _setters(Condition)
_EFFECT = _setters(Effect)
_ACTION = _setters(GroundAction)


def bulk_condition(pos: np.ndarray, neg: np.ndarray,
                   numeric: tuple[NumericCondition, ...]) -> Condition:
    c = _new(Condition)
    s_pos, s_neg, s_numeric = _CONDITION
    s_pos(c, pos)
    s_neg(c, neg)
    s_numeric(c, numeric)
    return c


def bulk_effect(add: np.ndarray, delete: np.ndarray, numeric: tuple[NumericEffect, ...],
                conditional: tuple[ConditionalEffect, ...]) -> Effect:
    e = _new(Effect)
    s_add, s_delete, s_numeric, s_conditional = _EFFECT
    s_add(e, add)
    s_delete(e, delete)
    s_numeric(e, numeric)
    s_conditional(e, conditional)
    return e


def bulk_action(name: str, args: tuple[str, ...], schema: int, durative: bool,
                start: Condition, overall: Condition, end: Condition, start_effect: Effect,
                end_effect: Effect, duration: tuple[DurationConstraint, ...]) -> GroundAction:
    a = _new(GroundAction)
    s_name, s_args, s_schema, s_durative, s_start, s_overall, s_end, s_se, s_ee, s_dur = _ACTION
    s_name(a, name)
    s_args(a, args)
    s_schema(a, schema)
    s_durative(a, durative)
    s_start(a, start)
    s_overall(a, overall)
    s_end(a, end)
    s_se(a, start_effect)
    s_ee(a, end_effect)
    s_dur(a, duration)
    return a
