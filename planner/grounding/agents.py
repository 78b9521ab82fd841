"""Which objects are the agents: the agent-type inference rule.

It lives in the grounding layer because it reads only the grounded task
(objects, types, schema parameters), and both the genetic planner
(:mod:`planner.ga.encoding`) and the Gantt charts (:mod:`planner.report`)
need it; ``planner.ga`` re-exports it.
"""

from __future__ import annotations

from planner.grounding.task import GroundTask


def objects_of(task: GroundTask, type_name: str) -> list[str]:
    return sorted(name for name, types in task.objects if type_name in types)


def subtypes(task: GroundTask) -> dict[str, set[str]]:
    """type -> the types whose every object is also of that type (itself included)."""
    members: dict[str, set[str]] = {}
    for name, types in task.objects:
        for t in types:
            members.setdefault(t, set()).add(name)
    out: dict[str, set[str]] = {t: set() for t in members}
    for t, objs in members.items():
        for s, sobjs in members.items():
            if sobjs <= objs:
                out[t].add(s)
    return out


def infer_agent_type(task: GroundTask) -> str | None:
    """The agent type of a task, or None for one implicit agent.

    Rule: a type (other than ``object``) is an agent type when **every**
    action schema has **exactly one** parameter whose declared type is that
    type or one of its subtypes: each action then has one actor.  Among
    several, the one with the fewest objects wins (the most specific), then
    the name.  Satellite: ``satellite`` (instruments are absent from
    ``turn_to``); logistics: ``vehicle`` (the common supertype of trucks and
    airplanes; ``place`` occurs twice in ``drive-truck``); gripper and
    blocks: none (``ball`` is absent from ``move``, ``block`` occurs twice in
    ``stack``), so one implicit agent.
    """
    if not task.schema_parameters:
        return None
    subs = subtypes(task)
    best: tuple[int, str] | None = None
    for t, covered in sorted(subs.items()):
        if t == "object":
            continue
        ok = True
        for params in task.schema_parameters:
            hits = sum(1 for _, ptypes in params if ptypes and all(p in covered for p in ptypes))
            if hits != 1:
                ok = False
                break
        if ok:
            key = (len(objects_of(task, t)), t)
            if best is None or key < best:
                best = key
    return None if best is None else best[1]
