"""``planner solve``: search a plan with the genetic planner.

The search's options are declared once (:func:`add_search_options`), for
``solve`` and ``replan`` alike; ``--objective pareto`` answers with a front
of plans (:mod:`planner.cli.front`).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Callable

from planner import argtypes as t
from planner import process
from planner.cli.answer import from_outcome, print_answer
from planner.cli.common import (EXIT_NEGATIVE, EXIT_OK, add_files, check_chart, check_outputs,
                                ga_config, load, report_unsolvable)
from planner.cli.progress import Progress
from planner.cli.wall import PHASE_FINISHING, SolveRun, prepare_search, run_walled
from planner.errors import OptionError
from planner.tolerance import VAL_TOLERANCE

OBJECTIVES = ["auto", "makespan", "energy", "weighted"]


def add_search_options(p: argparse.ArgumentParser, *, pareto: bool = False) -> None:
    """The genetic search's options (seed, sizes, stops, objective, weights,
    operators), with ``pareto`` the front's too."""
    p.add_argument("--seed", type=t.SEED, default=0, help="random seed (default 0)")
    p.add_argument("--population", type=t.POPULATION, help="individuals (default 200)")
    p.add_argument("--generations", type=t.GENERATIONS, help="generations (default 500)")
    p.add_argument("--time-limit", type=t.SECONDS,
                   help="seconds for the whole run at most (parsing to the written plan): "
                        "the best valid plan so far when it comes, else exit 1")
    p.add_argument("--patience", type=t.int_range(1),
                   help="stop after N generations without improvement")
    p.add_argument("--target-cost", type=t.float_range(),
                   help="stop when the best cost is at most this")
    p.add_argument("--threads", type=t.int_range(1),
                   help="threads simulating a batch of the population side by side "
                        "(default 1); the plan does not depend on it")
    p.add_argument("--objective", choices=OBJECTIVES + (["pareto"] if pareto else []),
                   help="what to minimise (default auto: from the problem's :metric)"
                        + ("; pareto: a front of plans, written as PLAN-1, PLAN-2, ..."
                           if pareto else ""))
    if pareto:
        _add_front_options(p)
    p.add_argument("--agent-type", help="the type whose objects are the agents (default inferred)")
    p.add_argument("--inactive-genes", type=t.int_range(0),
                   help="K inactive genes per chromosome (default 10)")
    p.add_argument("--elite", type=t.int_range(0), help="individuals kept unchanged (default 2)")
    p.add_argument("--operators", choices=["paper", "informed"],
                   help="the paper's operators, or those plus informed repair (default)")
    p.add_argument("--w-time", type=t.WEIGHT, help="W_i of eq. 4 (weighted objective)")
    p.add_argument("--w-energy", type=t.WEIGHT, help="W_j of eq. 4 (weighted objective)")
    p.add_argument("--w-agents", type=t.WEIGHT,
                   help="W_k of eq. 2: weight of the sum of agent times")
    p.add_argument("--energy-fluent", help="numeric function whose decrease is energy (eq. 3)")
    p.add_argument("--epsilon", type=t.float_range(positive=True),
                   help="separation of interfering happenings in the schedule "
                        f"(default {VAL_TOLERANCE:g})")


def _add_front_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--objectives", metavar="A,B[,C]",
                   help="pareto: two or three of makespan, energy and numeric fluents "
                        "(final value, minimised; default makespan,energy)")
    p.add_argument("--front-size", type=t.int_range(1),
                   help="pareto: plans written at most, spread along the front (default 20)")
    p.add_argument("--front-plot", metavar="FILE", help="pareto: draw the front (.png or .svg)")
    p.add_argument("--weighted-points", nargs="?", const="", metavar="WT:WE,...",
                   help="pareto: also run --objective weighted for these weight pairs (default "
                        "1:0,0.75:0.25,0.5:0.5,0.25:0.75,0:1), same settings and seed; "
                        "their plans are tabled, compared and drawn beside the front")


def add_parser(sub) -> None:
    p = sub.add_parser("solve", help="search a plan with the genetic planner "
                                     "(exit 0 plan found, 1 none, 2 bad input)")
    add_files(p)
    p.add_argument("-o", "--output", help="write the validated plan here (else to stdout)")
    add_search_options(p, pareto=True)
    p.add_argument("--gantt", metavar="FILE", help="draw the plan's Gantt chart (.png or .svg)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_solve)


def cmd_solve(args: argparse.Namespace) -> int:
    return run_walled(args, SolveRun, _solve)


def _check_front_options(args: argparse.Namespace) -> None:
    """The front's options need ``--objective pareto``."""
    if args.objective == "pareto":
        return
    for name in ("objectives", "front_size", "front_plot", "weighted_points"):
        if getattr(args, name) is not None:
            raise OptionError(f"--{name.replace('_', '-')} needs --objective pareto")


def _solve(args: argparse.Namespace, run: SolveRun) -> int:
    from planner import api

    _check_front_options(args)
    check_outputs(("-o", args.output), ("--gantt", args.gantt),
                  ("--front-plot", args.front_plot))
    check_chart(args.gantt)
    check_chart(args.front_plot)
    config = ga_config(args)
    loaded = load(args)
    process.freeze_heap()   # the wall's timer needs the GIL (planner.process)
    refusal = api.search_support(loaded)
    if refusal is not None:
        raise refusal
    run.durative = loaded.task.durative
    if loaded.unsolvable:
        return run.answer(lambda: report_unsolvable(args, loaded))
    if loaded.task.num_actions:
        prepare_search(args, run, loaded.task, config)
    progress = Progress(config.generations, not args.quiet and not args.json
                        and sys.stderr.isatty(), durative=loaded.task.durative)
    if args.objective == "pareto":
        from planner.cli.front import solve_front

        return solve_front(args, run, loaded, config, progress)
    outcome = _search(args, run, loaded, config, progress)
    run.phase = PHASE_FINISHING
    if outcome.solved and args.gantt:
        from planner.report import gantt

        gantt(loaded.task, outcome.scheduled, args.gantt, energy_fluent=config.energy_fluent,
              agent_type=config.agent_type, title=f"{loaded.task.problem_name}: genetic planner")

    def output() -> int:
        if outcome.solved and args.output:
            from planner.plans.planfile import write_plan

            write_plan(outcome.scheduled, args.output)
        print_answer(from_outcome(outcome, loaded.task.durative), outcome.scheduled,
                     json=args.json, output=args.output,
                     seconds=time.monotonic() - run.started)
        return EXIT_OK if outcome.solved else EXIT_NEGATIVE

    return run.answer(output)


def _search(args: argparse.Namespace, run: SolveRun, loaded, config, progress):
    """``api.solve`` with the run's hooks (:func:`hooks`)."""
    from planner import api

    on_plan, on_generation = hooks(run, lambda: progress)
    if run.deadline is not None:
        process.pause_collector()      # until the first generation (run.on_generation)
    run.search_started = time.monotonic()
    try:
        return api.solve(loaded, config, seed=args.seed, callback=on_generation,
                         on_plan=on_plan, deadline=run.deadline, started=run.started)
    finally:
        progress.close()


def hooks(run: SolveRun, progress: Callable[[], Progress]):
    """The search's ``on_plan`` and ``callback``: each valid plan to the run
    (and ``-o``) and to the progress bar (``progress()``: the one of the
    moment), each generation to both."""
    def on_plan(improvement) -> None:
        run.on_plan(improvement)
        progress().plan(improvement)

    def on_generation(generation: int, stats) -> None:
        run.on_generation(generation, stats)
        progress()(generation, stats)

    return on_plan, on_generation
