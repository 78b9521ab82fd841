"""``planner ground``: parse and ground a problem, print its size."""

from __future__ import annotations

import argparse
from collections import Counter

from planner import argtypes as t
from planner.cli.common import EXIT_OK, add_files, load, print_json


def add_parser(sub) -> None:
    p = sub.add_parser("ground", help="parse and ground a problem, print its size")
    add_files(p)
    p.add_argument("--list", action="store_true", help="print every grounded action")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--max-actions", type=t.int_range(1), default=2_000_000,
                   help="stop with an error when grounding exceeds this many actions")
    p.set_defaults(func=cmd_ground)


def ground_counts(task) -> dict:
    """What `planner ground` reports of a grounded task (also the playground's Ground)."""
    per_schema = Counter(a.name for a in task.actions)
    counts = {
        "domain": task.domain_name,
        "problem": task.problem_name,
        "objects": len(task.objects),
        "facts": task.num_facts,
        "fluents": task.num_fluents,
        "actions": len({(a.name, a.args) for a in task.actions}),
        "variants": task.num_actions,
        "per_schema": {s: per_schema.get(s, 0) for s in task.schemas},
        "durative": task.durative,
    }
    if task.timed is not None:   # PDDL 2.2, only where the files use it
        counts["timed_literals"] = len(task.timed)
    if task.derived is not None:
        counts["derived_rules"] = len(task.derived)
        counts["derived_facts"] = int(task.derived.derived.sum())
    if task.preferences is not None:   # PDDL 3
        counts["preferences"] = len(task.preferences.names)
        counts["goal_preference_instances"] = len(task.preferences.goal)
        counts["precondition_preferences"] = len(_counted_by_actions(task))
    if task.constraints:               # PDDL 3 state-trajectory constraints
        counts["constraints"] = len(task.constraints)
        counts["hard_constraints"] = sum(c.preference is None for c in task.constraints)
    return counts


def _counted_by_actions(task) -> set[int]:
    """The counters ``(is-violated p)`` of the precondition preferences: those
    some action's effect increases (compiled into counting effects) and the
    ``over all`` ones (counted on the trajectory)."""
    counters = set(task.preferences.counter.tolist())
    out: set[int] = {g.counter for g in task.preferences.during}
    for a in task.actions:
        for eff in (a.start_effect, a.end_effect):
            for c in eff.conditional:
                out.update(n.fluent for n in c.effect.numeric if n.fluent in counters)
    return out


def cmd_ground(args: argparse.Namespace) -> int:
    from planner.grounding import GroundingLimits

    task = load(args, GroundingLimits(max_actions=args.max_actions)).task
    counts = ground_counts(task)
    if args.json:
        if args.list:
            counts["grounded_actions"] = sorted({a.label for a in task.actions})
        print_json(counts)
        return EXIT_OK
    print(f"domain {counts['domain']}, problem {counts['problem']}"
          f"{' (durative)' if task.durative else ''}")
    for key in ("objects", "facts", "fluents", "actions"):
        print(f"  {key:<8} {counts[key]}")
    if task.timed is not None:
        times = task.timed.time
        span = f", from time {times[0]:g} to {times[-1]:g}" if len(times) else ""
        print(f"  timed    {len(task.timed)} timed initial literals{span}")
    if task.derived is not None:
        print(f"  derived  {len(task.derived)} rules for {counts['derived_facts']} derived facts, "
              f"{len(task.derived.strata) - 1} strat{'um' if len(task.derived.strata) == 2 else 'a'}")
    if task.preferences is not None:
        print(f"  prefs    {counts['preferences']} preferences: "
              f"{counts['goal_preference_instances']} goal preference instances, "
              f"{counts['precondition_preferences']} counted in action preconditions")
    if task.constraints:
        print(f"  constr   {counts['constraints']} ground trajectory constraints, "
              f"{counts['hard_constraints']} hard, "
              f"{counts['constraints'] - counts['hard_constraints']} in preferences")
    if task.num_actions != counts["actions"]:
        print(f"  ({task.num_actions} variants: disjunctive conditions split into conjunctions)")
    for schema, n in counts["per_schema"].items():
        print(f"    {schema}: {n}")
    if args.list:
        for label in sorted({a.label for a in task.actions}):
            print(label)
    return EXIT_OK
