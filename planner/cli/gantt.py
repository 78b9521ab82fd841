"""``planner gantt``: a plan's Gantt chart with the agents' energy."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from planner.cli.common import EXIT_OK, add_files, load


def add_parser(sub) -> None:
    p = sub.add_parser("gantt", help="draw a plan's Gantt chart with battery levels")
    add_files(p, plan=True)
    p.add_argument("-o", "--output", required=True, help="the chart file (.png or .svg)")
    p.add_argument("--agent-type", help="the type whose objects are the agents (default inferred)")
    p.add_argument("--energy-fluent", help="the per-agent energy fluent (default: battery, energy, "
                                           "fuel or charge when the task has one)")
    p.add_argument("--title", help="the chart's title (default: the problem's name and "
                                   "the plan file's)")
    p.set_defaults(func=cmd_gantt)


def cmd_gantt(args: argparse.Namespace) -> int:
    from planner.plans.planfile import read_plan
    from planner.report import gantt

    loaded = load(args)
    plan = read_plan(args.plan)
    result = loaded.validate(plan)
    if not result.valid:
        print(f"warning: the plan is not valid: {result.message}", file=sys.stderr)
    title = args.title or f"{loaded.task.problem_name}: {Path(args.plan).name}"
    path = gantt(loaded.task, plan, args.output, energy_fluent=args.energy_fluent,
                 agent_type=args.agent_type, title=title)
    print(f"wrote {path}")
    return EXIT_OK
