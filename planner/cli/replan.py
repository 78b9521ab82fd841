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
from dataclasses import dataclass

from planner import argtypes as t
from planner import process
from planner.cli.common import (EXIT_NEGATIVE, EXIT_OK, add_files, check_chart, check_outputs,
                                ga_config, load, print_json, print_warnings)
from planner.cli.progress import Progress
from planner.cli.solve import add_search_options, hooks
from planner.cli.wall import PHASE_FINISHING, SolveRun, prepare_search, run_walled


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
        seconds = time.monotonic() - self.started
        if best is None and not args.json:
            print(f"; no valid plan found: {self.why()}")
            self.compiling_note()
            return EXIT_NEGATIVE
        print_replanned(ReplanAnswer(
            status="solved" if best else "unsolved", at=getattr(args, "at", None),
            execution=ex, plan=best.plan if best else None,
            makespan=best.makespan if best else None, metric=best.metric if best else None,
            first_plan_seconds=self.records[0].seconds if best else None,
            state=getattr(args, "state_out", None) if self.state_written else None,
            output=args.output,
            message=f"stopped: {self.why()}" if best else f"no valid plan found: {self.why()}",
            notes=(), stopped=self.why()), seconds, json=args.json)
        return EXIT_OK if best is not None else EXIT_NEGATIVE


@dataclass(frozen=True)
class ReplanAnswer:
    """What a re-plan answers, from its outcome or at the wall (one shape,
    so that the JSON keys and the summary line are made once).  ``status``:
    unchanged, solved or unsolved; ``execution``: the plan run up to T
    (None at a wall before it was known); ``plan``: the new plan (None at
    the wall without one); ``state`` and ``output`` the files written;
    ``stopped``: why the wall stopped the run."""

    status: str
    at: float | None
    execution: object | None
    plan: object | None
    makespan: float | None
    metric: float | None
    first_plan_seconds: float | None
    state: str | None
    output: str | None
    message: str
    notes: tuple[str, ...]
    stopped: str | None = None

    @property
    def solved(self) -> bool:
        return self.status != "unsolved"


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
    return run_walled(args, ReplanRun, _replan)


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
    if event is not None:
        _check_replan_event(event, args.at)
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
    print_replanned(_from_outcome(args, outcome), outcome.seconds, json=args.json)
    return EXIT_OK if outcome.solved else EXIT_NEGATIVE


def _from_outcome(args: argparse.Namespace, outcome) -> ReplanAnswer:
    return ReplanAnswer(
        status="unchanged" if outcome.unchanged else "solved" if outcome.solved else "unsolved",
        at=args.at, execution=outcome.execution, plan=outcome.scheduled,
        makespan=outcome.validation.makespan, metric=outcome.validation.metric,
        first_plan_seconds=outcome.first_plan_seconds, state=args.state_out,
        output=args.output, message=outcome.validation.message, notes=tuple(outcome.notes))


def _round(x: float | None) -> float | None:
    return None if x is None else round(x, 3)


def replan_json(a: ReplanAnswer, seconds: float) -> dict:
    """The JSON answer; ``seconds`` since the process started."""
    ex = a.execution
    return {
        "status": a.status, "valid": a.solved, "at": a.at,
        "finished": len(ex.finished) if ex else None,
        "running": len(ex.running) if ex else None,
        "aborted": ex.aborted if ex else None,
        "remaining": len(ex.remaining) if ex else None,
        "actions": len(a.plan.steps) if a.plan is not None else 0,
        "makespan": a.makespan, "metric": a.metric, "seconds": round(seconds, 3),
        "first_plan_seconds": _round(a.first_plan_seconds),
        "state": a.state, "plan": a.output if a.solved else None,
        "message": a.message, "notes": list(a.notes)}


def print_replanned(a: ReplanAnswer, seconds: float, *, json: bool) -> None:
    """The answer of ``planner replan``: JSON, or the notes, the summary
    line and the plan (unless written to a file)."""
    if json:
        print_json(replan_json(a, seconds))
        return
    for note in a.notes:     # e.g. T after the plan's end
        print("; " + note)
    ex = a.execution
    how = {"unchanged": "unchanged: the remaining steps are still valid",
           "solved": "re-planned", "unsolved": "no valid plan found"}[a.status]
    summary = (f"; {how} at {a.at:g}: {len(ex.finished)} done, {len(ex.running)} "
               f"{'aborted' if ex.aborted else 'running'}, {len(ex.remaining)} remaining; ")
    if a.solved:
        summary += (f"{len(a.plan.steps)} actions, makespan {a.makespan:g} from the state "
                    f"(time 0 = {a.at:g}), ")
    if a.stopped:
        summary += f"stopped: {a.stopped}, "
    summary += f"{seconds:.2f} s"
    if a.first_plan_seconds is not None and a.status != "unchanged":
        summary += f", first valid plan at {a.first_plan_seconds:.2f} s"
    if a.state:
        summary += f"; state written to {a.state}"
    if not a.solved:
        print(summary)
        print("; " + a.message)
    else:
        _print_plan(summary, a.output, a.plan)


def _check_replan_event(event, at: float) -> None:
    """A monitor's words in a re-plan's event file: ``:at`` must be ``--at``,
    ``(:longer ...)`` is refused (a re-plan takes the plan as it ran)."""
    from planner.errors import PDDLSemanticError

    if event.longer:
        raise PDDLSemanticError("(:longer ...) is for planner monitor's scripts: a re-plan "
                                "takes the running steps as planned", event.longer[0].span,
                                hint="run planner monitor with this event in its --events")
    if event.at is not None and abs(event.at - at) > 1e-9:
        raise PDDLSemanticError(f"the event says :at {event.at:g}, the re-plan is --at {at:g}",
                                event.span, hint="drop :at, or give the same time")

