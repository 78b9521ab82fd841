"""``planner replan``: re-plan a running mission at time T after an event.

The new plan's times count from the state at T (0 = T), as VAL checks it
against the state file (``--state-out``).  The search takes solve's options
(:func:`planner.cli.solve.add_search_options`).
"""

from __future__ import annotations

import argparse

from planner import argtypes as t
from planner.cli.common import (EXIT_NEGATIVE, EXIT_OK, add_files, check_chart, ga_config, load,
                                print_json, print_warnings)
from planner.cli.solve import add_search_options


def add_parser(sub) -> None:
    p = sub.add_parser("replan", help="re-plan a running mission at time T after an event "
                                      "(exit 0 plan, 1 none, 2 bad input)")
    add_files(p, plan=True)
    p.add_argument("--at", type=t.float_range(0.0), required=True, metavar="T",
                   help="the re-planning time, in the plan's time units")
    p.add_argument("--event", metavar="FILE", help="a (:event ...) file: what changed at T")
    p.add_argument("--abort-running", action="store_true",
                   help="drop the steps running at T (their start effects stay); "
                        "default: they finish")
    p.add_argument("-o", "--output", help="write the new plan here (times from the state)")
    p.add_argument("--state-out", metavar="FILE",
                   help="write the state at T as a PDDL problem (check the new plan with VAL)")
    p.add_argument("--gantt", metavar="FILE",
                   help="draw the old plan, T and the new plan in one chart (.png or .svg)")
    add_search_options(p, time_limit_help="seconds for the search")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=cmd_replan)


def cmd_replan(args: argparse.Namespace) -> int:
    """Re-plan at --at: the state at T (--state-out), the new plan (-o), with
    times counted from that state (0 = T), as VAL checks it against the state."""
    from planner import api
    from planner.fileio import write_text_atomic
    from planner.pddl.event import read_event
    from planner.plans.planfile import read_plan, write_plan

    check_chart(args.gantt)
    config = ga_config(args)
    if args.time_limit is not None:
        config = config.with_(time_limit=args.time_limit)
    loaded = load(args)
    plan = read_plan(args.plan)
    event = read_event(args.event) if args.event else None
    outcome = api.replan(loaded, plan, args.at, event=event, abort_running=args.abort_running,
                         config=config, seed=args.seed, tolerance=args.tolerance,
                         state_file=args.state_out or f"<state at {args.at:g}>")
    seen = {str(w) for w in loaded.warnings}
    print_warnings(args, [w for w in outcome.state.warnings if str(w) not in seen])
    if args.state_out:
        write_text_atomic(args.state_out, outcome.state_text)
    if outcome.solved and args.output:
        write_plan(outcome.scheduled, args.output)
    if outcome.solved and args.gantt:
        from planner.report.replan_chart import replan_gantt

        replan_gantt(loaded.task, plan, outcome.state.task, outcome.scheduled, args.at,
                     args.gantt, title=f"{loaded.task.problem_name}: re-planned at {args.at:g}")
    _print_replanned(args, outcome)
    return EXIT_OK if outcome.solved else EXIT_NEGATIVE


def _print_replanned(args: argparse.Namespace, outcome) -> None:
    """The answer of ``planner replan``: JSON, or the notes, the summary
    line and the plan."""
    ex = outcome.execution
    if args.json:
        print_json({
            "status": "unchanged" if outcome.unchanged else
                      "solved" if outcome.solved else "unsolved",
            "valid": outcome.solved, "at": args.at, "finished": len(ex.finished),
            "running": len(ex.running), "aborted": ex.aborted, "remaining": len(ex.remaining),
            "actions": len(outcome.scheduled.steps), "makespan": outcome.validation.makespan,
            "metric": outcome.validation.metric, "seconds": round(outcome.seconds, 3),
            "first_plan_seconds": None if outcome.first_plan_seconds is None
            else round(outcome.first_plan_seconds, 3),
            "state": args.state_out, "plan": args.output if outcome.solved else None,
            "message": outcome.validation.message, "notes": list(outcome.notes)})
        return
    for note in outcome.notes:     # e.g. T after the plan's end
        print("; " + note)
    how = ("unchanged: the remaining steps are still valid" if outcome.unchanged else
           "re-planned" if outcome.solved else "no valid plan found")
    summary = (f"; {how} at {args.at:g}: {len(ex.finished)} done, {len(ex.running)} "
               f"{'aborted' if ex.aborted else 'running'}, {len(ex.remaining)} remaining; ")
    if outcome.solved:
        summary += (f"{len(outcome.scheduled.steps)} actions, makespan "
                    f"{outcome.validation.makespan:g} from the state (time 0 = {args.at:g}), ")
    summary += f"{outcome.seconds:.2f} s"
    if outcome.first_plan_seconds is not None and not outcome.unchanged:
        summary += f", first valid plan at {outcome.first_plan_seconds:.2f} s"
    if args.state_out:
        summary += f"; state written to {args.state_out}"
    if not outcome.solved:
        print(summary)
        print("; " + outcome.validation.message)
    elif args.output:
        print(summary + f"; plan written to {args.output}")
    else:
        from planner.plans.planfile import format_plan

        print(summary)
        print(format_plan(outcome.scheduled), end="")
