"""The constructor's simulation of a durative task: the kernel's snap walk.

The fitness kernel walks a durative task's genes as PDDL 2.1 snap actions
(:mod:`planner.ga.sim.snap`): a start happens at its earliest time, its end
is pending and happens when its time comes, or earlier when a later start
needs it or clashes with it, or after the last gene.  A construction that
simulated each step start-to-end (its end effects at once) could not build
a step that must run *during* another (a fuse mended in a match's light:
the light is gone at the match's end) and its state after a prefix was not
the kernel's.  So the construction places its steps in the same walk, the
readable reference of the kernel (:class:`planner.ga.sim.simulate._Walk`,
which the kernel is tested against), one start at a time:

- :func:`place`: the walk after starting a step, or None when the kernel
  would fault there: the start fails (rules 0, 3 and 4), an end that
  happens on the way fails its end condition or breaks a running action's
  over-all condition, or an end pending before the new step's own end
  would break the new step's over-all condition (its invariant, protected
  while it runs; the walk's stretch has already moved what it could);
- :func:`seen`: what the construction's reasoning sees: the facts that
  hold now (the running actions' start effects among them) or will hold
  once a pending end happens (the walk lets it happen when a start needs
  it);
- :func:`finish`: the walk after the pending ends happened in time order
  (the end of the chromosome), with the faults they made.

A placement never changes the walk it was given (it works on a fork), so a
construction's failed branch is taken back by keeping the old walk.
Timed initial literals and derived predicates are walked by the kernel
only (the reference does not model them): a PDDL 2.2 durative task is
still constructed with the compressed step.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from planner.ga.sim.simulate import _Walk
from planner.grounding.task import GroundTask

__all__ = ["ending", "faulted", "finish", "fork", "key", "new_walk", "place", "seen", "values"]


def new_walk(task: GroundTask, eps: float, parts: dict | None = None) -> _Walk:
    """The walk of an empty chromosome of ``task`` (``eps``: the fitness
    model's separation of interfering happenings); ``parts``: a cache of the
    actions' event items to share with the other walks of the same task
    (each walk would build them again: most of a short construction's time)."""
    w = _Walk(task, eps)
    if parts is not None:
        w.parts = parts
    return w


def fork(w: _Walk) -> _Walk:
    """A copy of ``w`` that can walk on without changing ``w``: its arrays,
    lists and dicts copied (their entries too: the stretch moves a pending
    end in place), the task and the table cache shared.  States are never
    changed in place (:func:`planner.grounding.semantics.apply` makes new
    ones), so they are shared."""
    new = copy.copy(w)
    for f in dataclasses.fields(w):
        v = getattr(w, f.name)
        if f.name == "parts":
            continue
        if isinstance(v, np.ndarray):
            setattr(new, f.name, v.copy())
        elif isinstance(v, list):
            setattr(new, f.name, [copy.copy(x) for x in v])
        elif isinstance(v, dict):
            setattr(new, f.name, dict(v))
    return new


def _faults(w: _Walk) -> int:
    return w.end_faults + w.invariant_faults


def place(w: _Walk, a: int, agent: int, step: int) -> _Walk | None:
    """The walk after the start of grounded action ``a`` by ``agent`` as
    applied step number ``step``, or None if the kernel would fault on the
    way (see the module docstring)."""
    new = fork(w)
    kind = new.start(a, agent, step)[0]
    if kind != "applied" or _faults(new) > _faults(w):
        return None
    mine = next((e for e in new.pending if e.step == step), None)
    if mine is None or not new.pending or new.pending[0] is mine:
        return new      # ended at once (zero duration), or no end pending before its own
    if new.task.actions[a].overall.is_empty():
        return new      # nothing to protect
    # the ends pending before its own happen while it runs: its over-all
    # condition must survive them (the kernel would count the invariant broken)
    ahead = fork(new)
    while ahead.pending and ahead.pending[0].step != step:
        ahead.happen(ahead.pending.pop(0))
        if next(e for e in ahead.pending if e.step == step).broken:
            return None
    return new


def seen(w: _Walk) -> np.ndarray:
    """bool[F]: the facts that hold now or that a pending end adds (what a
    step's condition may count on: the walk makes that end happen when a
    start needs it)."""
    return _pending_ends(w, w.state.facts.copy(), "add")


def ending(w: _Walk) -> np.ndarray:
    """bool[F]: the facts a pending end deletes (they hold now, and may be
    gone before a step that counts on them ends)."""
    return _pending_ends(w, np.zeros(len(w.state.facts), dtype=bool), "delete")


def _pending_ends(w: _Walk, out: np.ndarray, side: str) -> np.ndarray:
    """``out`` with the facts the pending ends' effects ``side`` (add or
    delete) name set."""
    actions = w.task.actions
    for e in w.pending:
        facts = getattr(actions[e.action].end_effect, side)
        if len(facts):
            out[np.asarray(facts)] = True
    return out


def finish(w: _Walk) -> _Walk:
    """The walk after every pending end of ``w`` happened, in time order
    (``w`` unchanged): the state the goal is checked in, and whether the
    ends faulted (:func:`faulted`)."""
    new = fork(w)
    while new.pending:
        new.happen(new.pending.pop(0))
    return new


def faulted(before: _Walk, after: _Walk) -> bool:
    """Whether ends walked from ``before`` to ``after`` faulted (an end
    condition failed, an over-all condition broke)."""
    return _faults(after) > _faults(before)


def values(w: _Walk) -> np.ndarray:
    """float64[N + 1]: the fluents now, and a slot for a step's duration (as
    the constructor's tables read them)."""
    return np.append(np.asarray(w.state.values, dtype=np.float64), np.nan)


def key(w: _Walk) -> bytes:
    """What tells two walks apart for a search over them: the facts, the
    fluents and the actions still running (not their times)."""
    return (w.state.facts.tobytes() + np.asarray(w.state.values).tobytes()
            + np.asarray([e.action for e in w.pending], dtype=np.int64).tobytes())

