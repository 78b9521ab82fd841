"""The ``planner`` command: a thin argparse shell over :mod:`planner.api`.

Exit status: 0 success (valid plan, plan found), 1 a well-formed answer that
is negative (invalid plan, no valid plan found), 2 bad input (any
:class:`PlannerError`: syntax, undefined names, missing files...).  Bad input
never shows a Python traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from typing import Callable, Sequence

from planner.errors import PlannerError

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2


def _print_json(data: object) -> None:
    print(json.dumps(data, indent=2, sort_keys=False))


# ------------------------------------------------------------------ ground
def cmd_ground(args: argparse.Namespace) -> int:
    from planner import api
    from planner.grounding import GroundingLimits

    loaded = api.load(args.domain, args.problem,
                      GroundingLimits(max_actions=args.max_actions))
    task = loaded.task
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
    if args.json:
        if args.list:
            counts["grounded_actions"] = sorted({a.label for a in task.actions})
        _print_json(counts)
        return EXIT_OK
    print(f"domain {counts['domain']}, problem {counts['problem']}"
          f"{' (durative)' if task.durative else ''}")
    for key in ("objects", "facts", "fluents", "actions"):
        print(f"  {key:<8} {counts[key]}")
    if task.num_actions != counts["actions"]:
        print(f"  ({task.num_actions} variants: disjunctive conditions split into conjunctions)")
    for schema, n in counts["per_schema"].items():
        print(f"    {schema}: {n}")
    if args.list:
        for label in sorted({a.label for a in task.actions}):
            print(label)
    return EXIT_OK


# --------------------------------------------------------- validate/explain
def _validate(args: argparse.Namespace):
    from planner import api
    from planner.plans.planfile import read_plan

    loaded = api.load(args.domain, args.problem)
    plan = read_plan(args.plan)
    return loaded, plan, loaded.validate(plan, tolerance=args.tolerance)


def cmd_validate(args: argparse.Namespace) -> int:
    from planner.plans.explain import to_json

    _, _, result = _validate(args)
    if args.json:
        _print_json(to_json(result))
    elif result.valid:
        metric = "" if result.metric is None else f", metric {result.metric:g}"
        print(f"VALID: makespan {result.makespan:g}{metric}")
    else:
        print(f"INVALID: {result.message}")
    return EXIT_OK if result.valid else EXIT_NEGATIVE


def cmd_explain(args: argparse.Namespace) -> int:
    from planner.plans.explain import explain

    loaded, plan, result = _validate(args)
    print(explain(loaded.task, plan, result))
    return EXIT_OK if result.valid else EXIT_NEGATIVE


# ------------------------------------------------------------------ parser
def _add_files(p: argparse.ArgumentParser, plan: bool = False) -> None:
    p.add_argument("domain", help="PDDL domain file")
    p.add_argument("problem", help="PDDL problem file")
    if plan:
        p.add_argument("plan", help="plan file (IPC format, sequential or temporal)")
        p.add_argument("--tolerance", type=float, default=0.01,
                       help="minimum separation of interfering happenings (VAL's default 0.01)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="planner",
        description="A PDDL-driven genetic planner: ground, validate, explain and solve.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("ground", help="parse and ground a problem, print its size")
    _add_files(p)
    p.add_argument("--list", action="store_true", help="print every grounded action")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--max-actions", type=int, default=2_000_000,
                   help="stop with an error when grounding exceeds this many actions")
    p.set_defaults(func=cmd_ground)

    p = sub.add_parser("validate", help="check a plan (exit 0 valid, 1 invalid, 2 bad input)")
    _add_files(p, plan=True)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("explain", help="step-by-step trace of a plan, for learning STRIPS")
    _add_files(p, plan=True)
    p.set_defaults(func=cmd_explain)

    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except PlannerError as err:
        print(err.render(), file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
