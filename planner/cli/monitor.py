"""``planner monitor``: follow a mission along its plan through timed events.

At each event of the script (``(:event :at T ...)`` forms, in time order)
the mission's state is computed along the plan being executed, the event
applied, and the rest of the plan checked from there; when it no longer
holds, the warm-started search re-plans within ``--budget`` seconds and the
mission goes on with the new plan (:mod:`planner.api.monitor`).  The folder
``--out`` gets, each written atomically: ``timeline.plan`` (the steps that
ran, in mission time, with their vehicle), ``plan-0.plan`` (the plan given)
and for each event K ``state-K.pddl`` (the state then) and, when the plan
changed, ``plan-K.plan`` (times from that state, as VAL checks it against
``state-K.pddl``), ``log.json`` (the events, the checks, the re-planning
times) and, with matplotlib, ``mission.png`` (the executed mission with the
events marked).  Exit 0 when the mission reached its goal, 1 when a
re-plan found no plan (the log says where and why), 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from planner import argtypes as t
from planner.cli.common import EXIT_NEGATIVE, EXIT_OK, add_files, load, print_json
from planner.errors import OutputFileError


def add_parser(sub) -> None:
    p = sub.add_parser("monitor", help="follow a mission along its plan through timed events, "
                                       "re-planning when the plan no longer holds "
                                       "(exit 0 completed, 1 stopped, 2 bad input)")
    add_files(p, plan=True)
    p.add_argument("--events", required=True, metavar="FILE",
                   help="the events: (:event :at T ...) forms in time order, in the words of "
                        "an event file, plus (:longer (STEP) F) for a running step that takes "
                        "F times its planned duration")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="folder for timeline.plan, plan-K.plan, state-K.pddl, log.json and "
                        "mission.png (made if missing)")
    p.add_argument("--budget", type=t.float_range(positive=True), default=2.0, metavar="S",
                   help="wall seconds a re-plan may take at each event (default 2)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the re-plans (default 0)")
    p.add_argument("--no-chart", action="store_true", help="skip mission.png")
    p.add_argument("--json", action="store_true", help="print the log as JSON")
    p.set_defaults(func=cmd_monitor)


def cmd_monitor(args: argparse.Namespace) -> int:
    """Run the mission of ``args.plan`` through ``args.events``."""
    from planner.api.monitor import Monitor
    from planner.fileio import atomic_output
    from planner.pddl.event import read_events
    from planner.plans.planfile import format_plan, read_plan

    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputFileError(f"cannot make the folder '{out}': {err.strerror}") from None
    loaded = load(args)
    plan = read_plan(args.plan)
    events = read_events(args.events)
    mon = Monitor(loaded, plan, budget=args.budget, seed=args.seed, tolerance=args.tolerance)

    def write(name: str, text: str) -> None:
        with atomic_output(out / name, "w") as fh:
            fh.write(text)

    write("plan-0.plan", format_plan(plan))
    for k, e in enumerate(events, 1):
        check = mon.event(e.at, e)
        write(f"state-{k}.pddl", check.state_text)
        if check.plan is not None and not check.holds:
            write(f"plan-{k}.plan", f"; the plan from the state at {check.at:g} "
                                    f"(state-{k}.pddl; times from it)\n"
                  + format_plan(check.plan))
        if not args.json:
            print(_line(k, check))
        if mon.stopped:
            break
    result = mon.finish()
    write("timeline.plan", _timeline_text(result))
    log = result.log()
    write("log.json", json.dumps(log, indent=2) + "\n")
    if not args.no_chart:
        _chart(result, out / "mission.png")
    if args.json:
        print_json(log)
    else:
        print(f"; mission {'completed' if result.completed else 'stopped'}: "
              f"{len(result.timeline)} steps ran, ending at {result.end:.3f}; "
              f"{sum(c.replanned for c in result.checks)} re-plan(s); written to {out}/")
    return EXIT_OK if result.completed else EXIT_NEGATIVE


def _line(k: int, check) -> str:
    """One event's line of the command's output."""
    from planner.api.monitor import makespan

    if check.holds:
        what = "the plan holds" + (" (a busy vehicle's next steps wait for it)"
                                   if check.delayed else "")
    elif check.plan is not None:
        what = (f"the plan no longer holds ({check.reason}); re-planned in "
                f"{check.seconds:.2f} s: {len(check.plan.steps)} steps, "
                f"makespan {makespan(check.plan):.3f} from the event")
    else:
        what = f"the plan no longer holds and no plan was found: {check.reason}"
    return f"; event {k} at {check.at:g}: {what}"


def _timeline_text(result) -> str:
    """The executed steps in mission time, each with its vehicle."""
    from planner.plans.planfile import format_plan
    from planner.plans.plan import Plan

    head = (f"; the executed mission: {len(result.timeline)} steps, mission time, "
            f"{'completed' if result.completed else 'stopped'}"
            + "".join(f"\n; event at {c.at:g}: "
                      + ("plan held" if c.holds else "re-planned" if c.plan is not None
                         else "no plan: mission stopped") for c in result.checks) + "\n")
    return head + format_plan(Plan(result.timeline, temporal=True))


def _chart(result, path: Path) -> None:
    """mission.png, when matplotlib is installed (the plots extra)."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return
    from planner.report.monitor_chart import monitor_gantt

    monitor_gantt(result, path)
