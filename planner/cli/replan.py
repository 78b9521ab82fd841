"""``planner replan``: re-plan a running mission at time T after an event.

The new plan's times count from the state at T (0 = T), as VAL checks it
against the state file (``--state-out``).  The search takes solve's options
(:func:`planner.cli.solve.add_search_options`), ``--time-limit`` is the
same wall for the whole process as solve's (:class:`ReplanRun`).
"""

from __future__ import annotations

import argparse
import sys
import time

from planner import argtypes as t
from planner import process
from planner.cli.common import (EXIT_NEGATIVE, EXIT_OK, add_files, check_chart, check_outputs,
                                ga_config, load, print_json, print_warnings)
from planner.cli.progress import Progress
from planner.cli.solve import add_search_options, hooks
from planner.cli.wall import PHASE_FINISHING, SolveRun, prepare_search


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
    add_search_options(p)
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_replan)


class ReplanRun(SolveRun):
    """``planner replan``'s wall: :class:`~planner.cli.wall.SolveRun`'s,
    answering as a re-plan does (the state file is on disk once the search
    started: :attr:`state_written`)."""

    execution = None            # the plans.execute.Execution at T, once known
    state_written = False

    def _answer_at_the_wall(self) -> int:
        """The re-plan's answer at the wall (imports nothing, as solve's)."""
        args, ex = self.args, self.execution
        best = self.records[-1] if self.records else None
        at = getattr(args, "at", None)
        state = getattr(args, "state_out", None) if self.state_written else None
        seconds = time.monotonic() - self.started
        if args.json:
            print_json({
                "status": "solved" if best else "unsolved", "valid": best is not None,
                "at": at, "finished": len(ex.finished) if ex else None,
                "running": len(ex.running) if ex else None,
                "aborted": ex.aborted if ex else None,
                "remaining": len(ex.remaining) if ex else None,
                "actions": len(best.plan.steps) if best else 0,
                "makespan": best.makespan if best else None,
                "metric": best.metric if best else None, "seconds": round(seconds, 3),
                "first_plan_seconds": round(self.records[0].seconds, 3) if best else None,
                "state": state, "plan": args.output if best else None,
                "message": f"stopped: {self.why()}" if best else
                           f"no valid plan found: {self.why()}",
                "notes": []})
        elif best is None:
            print(f"; no valid plan found: {self.why()}")
            self.compiling_note()
        else:
            summary = (f"; re-planned at {at:g}: {len(ex.finished)} done, {len(ex.running)} "
                       f"{'aborted' if ex.aborted else 'running'}, {len(ex.remaining)} "
                       f"remaining; {len(best.plan.steps)} actions, makespan "
                       f"{best.makespan:g} from the state (time 0 = {at:g}), stopped: "
                       f"{self.why()}, {seconds:.2f} s, first valid plan at "
                       f"{self.records[0].seconds:.2f} s")
            if state:
                summary += f"; state written to {state}"
            _print_plan(summary, args.output, best.plan)
        return EXIT_OK if best is not None else EXIT_NEGATIVE


def _print_plan(summary: str, output: str | None, plan) -> None:
    """The summary line, then the plan unless it was written to ``output``."""
    if output:
        print(summary + f"; plan written to {output}")
        return
    # (at the wall too: a plan was reported, so the plans layer was imported long ago)
    from planner.plans.planfile import format_plan

    print(summary)
    print(format_plan(plan), end="")


def cmd_replan(args: argparse.Namespace) -> int:
    """Re-plan at --at: the state at T (--state-out), the new plan (-o), with
    times counted from that state (0 = T), as VAL checks it against the state.
    ``--time-limit`` is the same wall for the whole process as solve's."""
    run = getattr(args, "wall", None)       # armed by main, before the parser was built
    if run is None:
        run = ReplanRun(args, getattr(args, "started", None) or time.monotonic())
    run.args = args
    with process.collector_restored():
        try:
            return _replan(args, run)
        finally:
            run.close()     # whatever ended the run: the timer must not fire


def _replan(args: argparse.Namespace, run: ReplanRun) -> int:
    from planner import api
    from planner.pddl.event import read_event
    from planner.plans.planfile import read_plan

    check_outputs(("-o", args.output), ("--state-out", args.state_out),
                  ("--gantt", args.gantt))
    check_chart(args.gantt)
    config = ga_config(args)
    loaded = load(args)
    process.freeze_heap()   # as solve does: the wall's timer needs the GIL
    plan = read_plan(args.plan)
    event = read_event(args.event) if args.event else None
    run.durative = loaded.task.durative
    progress = Progress(config.generations, False)    # made when a search starts

    def before_search(execution, state, text: str) -> None:
        nonlocal progress
        run.execution = execution
        if state.task.num_actions:      # (a population refused: no state file either)
            prepare_search(args, run, state.task, config)
        if args.state_out:
            _write_state(run, args.state_out, text)
        progress = Progress(config.generations, not args.quiet and not args.json
                            and sys.stderr.isatty(), durative=state.task.durative)
        if run.deadline is not None:
            process.pause_collector()   # until the first generation (run.on_generation)
        run.search_started = time.monotonic()

    on_plan, on_generation = hooks(run, lambda: progress)
    try:
        outcome = api.replan(loaded, plan, args.at, event=event,
                             abort_running=args.abort_running, config=config, seed=args.seed,
                             tolerance=args.tolerance,
                             state_file=args.state_out or f"<state at {args.at:g}>",
                             callback=on_generation, on_plan=on_plan, deadline=run.deadline,
                             started=run.started, before_search=before_search)
    finally:
        progress.close()
    run.phase = PHASE_FINISHING
    seen = {str(w) for w in loaded.warnings}
    print_warnings(args, [w for w in outcome.state.warnings if str(w) not in seen])
    if outcome.solved and args.gantt:
        from planner.report.replan_chart import replan_gantt

        replan_gantt(loaded.task, plan, outcome.state.task, outcome.scheduled, args.at,
                     args.gantt, title=f"{loaded.task.problem_name}: re-planned at {args.at:g}")
    return run.answer(lambda: _answer(args, outcome))


def _write_state(run: ReplanRun, path: str, text: str) -> None:
    """The state file, once a search starts (so that a run the wall ends
    leaves it beside its plan), unless the wall has answered."""
    from planner.fileio import write_text_atomic

    with run.wall.lock:
        if run.wall.answered:
            return
        write_text_atomic(path, text)
        run.state_written = True


def _answer(args: argparse.Namespace, outcome) -> int:
    """The files (state, plan), then the answer; the exit status."""
    from planner.fileio import write_text_atomic
    from planner.plans.planfile import write_plan

    if args.state_out:
        write_text_atomic(args.state_out, outcome.state_text)
    if outcome.solved and args.output:
        write_plan(outcome.scheduled, args.output)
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
    else:
        _print_plan(summary, args.output, outcome.scheduled)
