"""Re-planning events: what changed in a mission while it ran.

``planner replan --event FILE`` reads one ``(:event ...)`` form, written
with the words of a problem's ``:init`` and ``:goal``, so that a mission
operator needs to learn nothing new::

    (:event
      (:objects rock-f - poi)                 ; new objects (for new tasks)
      (poi-at rock-f site-b)                  ; facts that became true
      (not (motion-free auv1))                ; facts that became false
      (= (battery auv2) 2500)                 ; a fluent's value now
      (decrease (battery auv3) 300)           ; ... or its change
      (:add-goal (imaged rock-f))             ; goals added
      (:remove-goal (at auv1 base)))          ; goals dropped (conjuncts of the goal)

The changes apply at the re-planning time, to the state the old plan reached
(:func:`apply_event`); the result is checked like any problem, so a fault
(an undefined object, a wrong arity, a goal to remove that the problem does
not have) is reported at its ``file:line:col`` in the event file.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lark import v_args

from planner.errors import PDDLSemanticError, PDDLSyntaxError, SourceSpan
from planner.pddl import model as m
from planner.pddl.checks import check_problem
from planner.pddl.parser import parse_text, read_source
from planner.pddl.transformer import NegInit, ToModel, strip_parens
from planner.pddl.writer import fluent_text, formula_text

@dataclass(frozen=True)
class FluentChange:
    """``(= (f a) 40)`` or ``(decrease (f a) 10)`` in an event."""

    op: str
    fluent: m.FluentRef
    value: float
    span: SourceSpan | None = None


@dataclass(frozen=True)
class Longer:
    """``(:longer (take-image auv5 anchor-e site-e) 1.5)`` in a monitor's
    event: that step, running at the event's time, takes ``factor`` times
    its planned duration (the world is slower than the model)."""

    name: str
    args: tuple[str, ...]
    factor: float
    span: SourceSpan | None = None

    @property
    def label(self) -> str:
        return f"({' '.join((self.name,) + self.args)})"


@dataclass(frozen=True)
class Event:
    """The changes of one event form, in file order within each kind;
    ``at``: its time (``(:event :at 800 ...)``, a monitor's script), and
    ``longer``: the running steps it makes last longer (the monitor's)."""

    objects: tuple[m.TypedName, ...] = ()
    true: tuple[m.Atom, ...] = ()
    false: tuple[m.Atom, ...] = ()
    changes: tuple[FluentChange, ...] = ()
    add_goals: tuple[m.Formula, ...] = ()
    remove_goals: tuple[m.Formula, ...] = ()
    span: SourceSpan | None = None
    at: float | None = None
    longer: tuple[Longer, ...] = ()

    @property
    def empty(self) -> bool:
        """No change to the state (``longer`` is a change of the plan's timing)."""
        return not (self.objects or self.true or self.false or self.changes
                    or self.add_goals or self.remove_goals)


@v_args(meta=True)
class _ToEvent(ToModel):
    """The problem transformer, with the event's own forms."""

    def event_change(self, meta, ch):
        op, fluent, value = ch
        return FluentChange(str(op).lower(), fluent, float(value), self._span(meta))

    def add_goal(self, meta, ch):
        return ("add_goal", tuple(strip_parens(ch)))

    def remove_goal(self, meta, ch):
        return ("remove_goal", tuple(strip_parens(ch)))

    def event_at(self, meta, ch):
        at = float(ch[0])
        if not at >= 0:
            raise PDDLSyntaxError(f"an event's time must be >= 0, not {ch[0]}", self._tspan(ch[0]))
        return ("at", at)

    def longer(self, meta, ch):
        *names, factor = strip_parens(ch)
        value = float(factor)
        if not value >= 1:
            raise PDDLSyntaxError(f"(:longer ...) takes a factor of at least 1, not {factor}",
                                  self._tspan(factor),
                                  hint="1.5: the step takes half as long again as planned")
        return Longer(str(names[0]).lower(), tuple(str(n).lower() for n in names[1:]), value,
                      self._span(meta))

    def events(self, meta, ch):
        return list(strip_parens(ch))

    def event(self, meta, ch):
        kinds: dict[str, list[Any]] = {k: [] for k in
                                       ("objects", "true", "false", "changes", "add", "remove",
                                        "longer")}
        at = None
        for c in strip_parens(ch):
            if isinstance(c, m.Atom):
                kinds["true"].append(c)
            elif isinstance(c, NegInit):
                kinds["false"].append(c.atom)
            elif isinstance(c, m.NumericInit):
                kinds["changes"].append(FluentChange("assign", c.fluent, c.value, c.span))
            elif isinstance(c, FluentChange):
                kinds["changes"].append(c)
            elif isinstance(c, m.TimedLiteral):
                raise PDDLSyntaxError("an event happens at the re-planning time: it takes no "
                                      "timed literal", c.span,
                                      hint="write the fact itself, or re-plan later")
            elif isinstance(c, tuple) and c[0] == "objects":
                kinds["objects"].extend(c[1])
            elif isinstance(c, tuple) and c[0] == "add_goal":
                kinds["add"].extend(c[1])
            elif isinstance(c, tuple) and c[0] == "remove_goal":
                kinds["remove"].extend(c[1])
            elif isinstance(c, tuple) and c[0] == "at":
                at = c[1]
            elif isinstance(c, Longer):
                kinds["longer"].append(c)
        return Event(tuple(kinds["objects"]), tuple(kinds["true"]), tuple(kinds["false"]),
                     tuple(kinds["changes"]), tuple(kinds["add"]), tuple(kinds["remove"]),
                     self._span(meta), at, tuple(kinds["longer"]))


def parse_event(text: str, file: str = "<event>") -> Event:
    """Parse the text of an event file (syntax only; :func:`apply_event`
    checks its names against the domain and problem)."""
    return parse_text(text, file, "event", _ToEvent)


def read_event(path: str | Path) -> Event:
    """Read and parse an event file."""
    return parse_event(read_source(path), str(path))


def parse_events(text: str, file: str = "<events>") -> list[Event]:
    """Parse a monitor's script: ``(:event :at T ...)`` forms, each with
    its time, in time order (syntax only, as :func:`parse_event`)."""
    events = parse_text(text, file, "events", _ToEvent)
    last = 0.0
    for e in events:
        if e.at is None:
            raise PDDLSyntaxError("an event of a monitor's script needs its time", e.span,
                                  hint="write (:event :at 800 ...): the mission time it happens")
        if e.at < last:
            raise PDDLSyntaxError(f"the events are not in time order: {e.at:g} after {last:g}",
                                  e.span)
        last = e.at
    return events


def read_events(path: str | Path) -> list[Event]:
    """Read and parse a monitor's script (:func:`parse_events`)."""
    return parse_events(read_source(path), str(path))


def _key(name: str, args: tuple[m.Term, ...]) -> tuple[str, tuple[str, ...]]:
    return name, tuple(t.name for t in args)


def _changed(op: str, old: float | None, value: float, span: SourceSpan | None,
             fluent: m.FluentRef) -> float:
    if op == "assign":
        return value
    if old is None:
        raise PDDLSemanticError(f"'{op}' of {fluent_text(fluent)}, which has no value "
                                "at the re-planning time", span,
                                hint="give its value with '(= ...)'")
    if op == "scale-down" and value == 0:
        raise PDDLSemanticError("'scale-down' by 0", span)
    return {"increase": old + value, "decrease": old - value,
            "scale-up": old * value, "scale-down": old / value if value else 0.0}[op]


def goal_parts(goal: m.Formula) -> tuple[m.Formula, ...]:
    """The top-level conjuncts of a goal."""
    return goal.parts if isinstance(goal, m.And) else (goal,)


def apply_event(domain: m.Domain, problem: m.Problem, event: Event) -> m.Problem:
    """``problem`` (a state, as :func:`planner.plans.execute.state_problem`
    writes it) changed by ``event``, checked against ``domain``.

    Facts are set true or false, fluents assigned or changed, objects
    added, goal conjuncts added or removed (a goal to remove must be a
    top-level conjunct of the goal, as text: ``(at auv1 base)``).  Raises
    :class:`PDDLSemanticError` at the event's position for a fault.
    """
    known = {o.name for o in problem.objects} | {c.name for c in domain.constants}
    for o in event.objects:
        if o.name in known:
            raise PDDLSemanticError(f"object '{o.name}' already exists", o.span,
                                    hint="an event's (:objects ...) declares new objects only")
    init = {_key(a.predicate, a.args): a for a in problem.init}
    for a in event.false:
        init.pop(_key(a.predicate, a.args), None)
    for a in event.true:
        init[_key(a.predicate, a.args)] = a
    values = {_key(n.fluent.function, n.fluent.args): n for n in problem.numeric_init}
    for c in event.changes:
        k = _key(c.fluent.function, c.fluent.args)
        old = values.get(k)
        new = _changed(c.op, None if old is None else old.value, c.value, c.span, c.fluent)
        values[k] = m.NumericInit(c.fluent, new, c.span)
    parts = list(goal_parts(problem.goal))
    for g in event.remove_goals:
        text = formula_text(g)
        found = [i for i, p in enumerate(parts) if formula_text(p) == text]
        if not found:
            raise PDDLSemanticError(f"the goal has no conjunct {text} to remove", _span_of(g),
                                    hint="(:remove-goal ...) names conjuncts of the problem's "
                                         "(:goal (and ...)) as they are written")
        del parts[found[0]]
    parts.extend(event.add_goals)
    changed = dataclasses.replace(
        problem, objects=problem.objects + event.objects, init=tuple(init.values()),
        numeric_init=tuple(values.values()), goal=m.And(tuple(parts), problem.goal.span))
    check_problem(domain, changed)
    return changed


def _span_of(f: m.Formula) -> SourceSpan | None:
    return getattr(f, "span", None)
