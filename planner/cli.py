"""The ``planner`` command: a thin argparse shell over :mod:`planner.api`.

Exit status: 0 success (valid plan, plan found), 1 a well-formed answer that
is negative (invalid plan, no valid plan found), 2 bad input (any
:class:`PlannerError`: syntax, undefined names, missing files...).  Bad input
never shows a Python traceback.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import sys
import threading
import time
from collections import Counter
from pathlib import Path
from typing import Callable, Sequence

from planner import __version__
from planner import argtypes as t
from planner.errors import OptionError, PlannerError
from planner.fileio import remove_unfinished   # here: the timer thread must import nothing

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2


def _print_json(data: object) -> None:
    print(json.dumps(data, indent=2, sort_keys=False))


def _load(args: argparse.Namespace, limits=None):
    """Load the command's domain and problem, with the files' warnings on
    stderr (one ``file:line:col: warning: ...`` a line), as every command does."""
    from planner import api

    loaded = api.load(args.domain, args.problem, limits)
    _print_warnings(args, loaded.warnings)
    return loaded


def _print_warnings(args: argparse.Namespace, warnings) -> None:
    """Warnings on stderr; notes (``PlannerWarning.note``: the files are
    right, e.g. a domain action no object of this problem takes part in)
    only for ``planner ground`` and with ``--verbose``: on every solve of
    the project's own case study they were noise."""
    verbose = getattr(args, "command", None) == "ground" or getattr(args, "verbose", False)
    for w in warnings:
        if verbose or not w.note:
            print(w, file=sys.stderr)


def _report_unsolvable(args: argparse.Namespace, loaded) -> int:
    """Say why no plan exists (known from grounding alone): exit 1, no search."""
    if args.json:
        _print_json({"status": "unsolvable", "valid": False, "reason": loaded.unsolvable})
    else:
        print(loaded.unsolvable)
    return EXIT_NEGATIVE


# ------------------------------------------------------------------ ground
def cmd_ground(args: argparse.Namespace) -> int:
    from planner.grounding import GroundingLimits

    loaded = _load(args, GroundingLimits(max_actions=args.max_actions))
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
    if task.timed is not None:   # PDDL 2.2, only where the files use it
        counts["timed_literals"] = len(task.timed)
    if task.derived is not None:
        counts["derived_rules"] = len(task.derived)
        counts["derived_facts"] = int(task.derived.derived.sum())
    if args.json:
        if args.list:
            counts["grounded_actions"] = sorted({a.label for a in task.actions})
        _print_json(counts)
        return EXIT_OK
    print(f"domain {counts['domain']}, problem {counts['problem']}"
          f"{' (durative)' if task.durative else ''}")
    for key in ("objects", "facts", "fluents", "actions"):
        print(f"  {key:<8} {counts[key]}")
    if task.timed is not None:
        t = task.timed.time
        span = f", from time {t[0]:g} to {t[-1]:g}" if len(t) else ""
        print(f"  timed    {len(task.timed)} timed initial literals{span}")
    if task.derived is not None:
        print(f"  derived  {len(task.derived)} rules for {counts['derived_facts']} derived facts, "
              f"{len(task.derived.strata) - 1} strat{'um' if len(task.derived.strata) == 2 else 'a'}")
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
    from planner.plans.planfile import read_plan

    loaded = _load(args)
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


# ------------------------------------------------------------------- solve
def _ga_config(args: argparse.Namespace):
    from planner.ga import GAConfig

    # --time-limit is a wall for the whole process (cmd_solve's deadline), not a GAConfig field
    fields = dict(population=args.population, generations=args.generations,
                  objective=None if args.objective == "pareto" else args.objective,
                  agent_type=args.agent_type, inactive_genes=args.inactive_genes,
                  elite=args.elite, operators=args.operators, patience=args.patience,
                  target_cost=args.target_cost, w_time=args.w_time, w_energy=args.w_energy,
                  w_agents=args.w_agents, energy_fluent=args.energy_fluent,
                  epsilon=args.epsilon, threads=args.threads)
    try:
        return GAConfig(**{k: v for k, v in fields.items() if v is not None})
    except ValueError as err:
        raise PlannerError(f"bad option: {err}") from err


class _Progress:
    """A tqdm bar over generations, on a terminal only; it also shows the
    best valid plan reported so far (:meth:`plan`)."""

    def __init__(self, total: int, enabled: bool, durative: bool = False) -> None:
        self.durative = durative
        self.bar = None
        self.best = None
        self.stats = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="gen", file=sys.stderr, leave=False)

    def __call__(self, generation: int, stats) -> None:
        self.stats = stats
        if self.bar is None:
            return
        self.bar.n = generation
        self.bar.set_postfix_str(_progress_text(stats, self.durative, self.best), refresh=False)
        self.bar.refresh()

    def plan(self, improvement) -> None:
        """A better valid plan was reported (the anytime hook)."""
        self.best = improvement
        if self.stats is not None:
            self(self.stats.generation, self.stats)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _progress_text(stats, durative: bool, plan=None) -> str:
    """The progress bar's postfix: best cost, feasibility, the makespan of
    the best feasible individual so far (temporal tasks) and the last valid
    plan reported (``plan``, a PlanImprovement: its makespan or metric and
    when it was found)."""
    text = f"best {stats.best_so_far:.2f} {'feasible' if stats.best_feasible else 'infeasible'}"
    if durative and stats.best_makespan == stats.best_makespan:   # not nan
        text += f", makespan {stats.best_makespan:.2f}"
    if plan is not None:
        value = (f"metric {plan.metric:g}" if plan.metric is not None and not durative else
                 f"makespan {plan.makespan:g}")
        text += f", valid plan: {value} at {plan.seconds:.1f} s"
    if stats.phase == "polish":
        text += ", polishing"
        if stats.polish_budget is not None:
            text += (f" ({_count(stats.polish_evaluations)} of at most "
                     f"{_count(stats.polish_budget)} evaluations)")
    return text


def _count(n: int) -> str:
    """A count of evaluations, short: 950, 12.3k, 4.56M."""
    return (f"{n}" if n < 1000 else f"{n / 1000:.3g}k" if n < 1_000_000 else
            f"{n / 1_000_000:.3g}M")


def _faults(outcome) -> list[str]:
    """The best individual's remaining faults, in words."""
    lines = [f"best individual: {outcome.validation.message}"]
    counts = {k: v for k, v in outcome.evolution.counts.items() if v}
    if counts:
        lines.append("fitness counts: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return lines


def _energy_text(ev, energy: float) -> str:
    """The energy of eq. 3 (``energy``, the answered plan's), when the search
    minimised it (alone or weighted)."""
    return f", energy {energy:g}" if ev.objective in ("energy", "weighted") else ""


def _solve_json(outcome, loaded, seconds: float) -> dict:
    """``seconds``: since the process started, the origin of every time in
    it (``first_plan_seconds``, the improvements', ``--time-limit``);
    ``search_seconds`` and ``polish_seconds`` are the spans of its parts."""
    ev, task, plan = outcome.evolution, loaded.task, outcome.scheduled
    steps = [{"agent": s.agent, "action": s.label, "start": s.start,
              "duration": s.duration} for s in plan.steps] if outcome.solved else []
    return {
        "status": "solved" if outcome.solved else "unsolved",
        "valid": outcome.solved,
        "makespan": outcome.validation.makespan if outcome.solved else None,
        "energy": outcome.energy,
        "cost": outcome.cost,
        "metric": outcome.validation.metric if outcome.solved else None,
        "actions": len(plan.steps),
        "agents_used": len({s.agent for s in plan.steps if s.agent is not None}),
        "generations": ev.generations,
        "evaluations": ev.evaluations,
        "seconds": round(seconds, 3),
        "search_seconds": round(ev.search_seconds, 3),
        "polish_seconds": round(ev.polish_seconds, 3),
        "polish_evaluations": ev.polish_evaluations,
        "polish_budget": ev.polish_budget,
        "seed": outcome.seed,
        "stop_reason": ev.stop_reason,
        "objective": ev.objective,
        "durative": task.durative,
        "faults": [] if outcome.solved else _faults(outcome),
        "first_plan_seconds": (None if outcome.first_plan_seconds is None
                               else round(outcome.first_plan_seconds, 3)),
        "improvements": [r.as_json() for r in outcome.improvements],
        "steps": steps,
    }


def _say_if_compiling() -> None:
    """One line on stderr before a search that must compile the kernel first
    (a fresh install, a new numba): otherwise the first run sits silent at 0."""
    from planner.ga.sim import kernel

    if not kernel.in_cache():
        # the figure is an idle machine's: under load the compile takes several times it
        print("planner: compiling the search kernel (first run only, about "
              f"{kernel.COMPILE_SECONDS} s on two idle cores, longer on a busy machine)",
              file=sys.stderr, flush=True)


def _compile_in_background(args: argparse.Namespace) -> "subprocess.Popen":
    """Start a child process that compiles the search kernel into numba's
    cache (a one-generation solve of the same files, in its own session, so
    that it outlives this process): under a time limit the first run waits
    for it rather than compiling itself, so that a compile the wall cuts
    short still completes and the next run finds it cached."""
    import subprocess

    cmd = [sys.executable, "-m", "planner", "solve", args.domain, args.problem, "--quiet",
           "--generations", "1", "--population", "10"]
    if args.agent_type:
        cmd += ["--agent-type", args.agent_type]
    return subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def process_start() -> float:
    """``time.monotonic()`` when this process started (Linux: its start
    time in /proc, so that the interpreter's start counts against
    ``--time-limit``); now where that cannot be read."""
    now = time.monotonic()
    try:
        with open("/proc/self/stat") as fh:
            ticks = int(fh.read().rsplit(")", 1)[1].split()[19])   # field 22, starttime
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return now
    return now - age if 0 <= age < 60 else now


PHASE_LOADING = "starting (imports, parsing, grounding)"
PHASE_STARTING = "loading the search kernel"
PHASE_COMPILING = "compiling the search kernel"
PHASE_SEARCHING = "searching"
PHASE_FINISHING = "polishing, scheduling and validating the final plan"


class _SolveRun:
    """What ``planner solve`` has reported so far, and its hard time limit.

    Every valid plan the anytime search reports is written to ``-o`` at once
    (atomically) and kept in :attr:`records`.  With ``--time-limit S`` a timer
    thread fires at S seconds after the process started: unless the run has
    answered by then (it is given up to :data:`GRACE` more seconds when a
    valid plan exists: it is most likely validating its final one), the
    timer removes any output file still being written, prints the answer
    for the best plan already validated (exit 0) or says that none was
    found and in which phase the time ran out (exit 1), and ends the
    process.  That is how
    the limit also bounds what cannot be interrupted, such as the first
    run's compile of the kernel (made by a child process that outlives this
    one, :func:`_compile_in_background`, so that it is not lost).
    :attr:`lock` makes each output (a plan file written, the final answer
    printed) happen whole, by one thread.
    """

    GRACE = 0.5

    def __init__(self, args: argparse.Namespace, started: float) -> None:
        self.args, self.started = args, started
        self.lock = threading.Lock()
        self.answered = False
        self.records: list = []          # the PlanImprovements reported, best last
        self.stats = None                # the last GenerationStats
        self.phase = PHASE_LOADING
        self.search_started: float | None = None
        self.durative = False
        self.compiler = None             # the child compiling the kernel, if any
        self._finished = threading.Event()
        self.deadline = None if args.time_limit is None else started + args.time_limit
        self._timer = None
        if self.deadline is not None:
            self._timer = threading.Timer(max(0.0, self.deadline - time.monotonic()), self._wall)
            self._timer.daemon = True
            self._timer.start()

    def on_plan(self, improvement) -> None:
        """A better valid plan: write it to ``-o`` now, so that a killed run
        leaves it behind."""
        from planner.plans.planfile import write_plan

        with self.lock:
            if self.answered:
                return
            if self.args.output:
                write_plan(improvement.plan, self.args.output)
            self.records.append(improvement)

    def on_generation(self, generation: int, stats) -> None:
        if self.stats is None:      # the first: see _solve
            gc.freeze()
            gc.enable()
        self.stats = stats
        self.phase = PHASE_FINISHING if stats.phase == "polish" else PHASE_SEARCHING

    def answer(self, output: Callable[[], int]) -> int:
        """Give the final answer (``output`` writes it and returns the exit
        status), unless the time limit has already answered."""
        with self.lock:
            if self.answered:       # the timer is ending the process
                threading.Event().wait()
            self.answered = True
            self._finished.set()
            self.cancel()
            return output()

    def cancel(self) -> None:
        """Stop the timer (the run has answered)."""
        if self._timer is not None:
            self._timer.cancel()

    def close(self) -> None:
        """The run is over, answered or not: the timer does nothing now."""
        with self.lock:
            self.answered = True
            self.cancel()

    def _wall(self) -> None:
        if self.records:    # a valid plan exists: let the run finish its better one
            self._finished.wait(self.GRACE)
        with self.lock:
            if self.answered:
                return
            self.answered = True
            remove_unfinished()
            try:
                code = self._answer_at_the_wall()
            except BaseException:  # noqa: BLE001 - the process must end now, whatever happens
                code = EXIT_NEGATIVE
            _exit_now(code)

    def _answer_at_the_wall(self) -> int:
        """Print the answer at the wall; the exit status.  (It imports
        nothing: the main thread may be importing the same modules, which
        another thread would see half made.)"""
        args, st = self.args, self.stats
        best = self.records[-1] if self.records else None
        limit = f"time limit of {args.time_limit:g} s"
        why = f"the {limit} came while {self.phase}"
        seconds = time.monotonic() - self.started   # the origin of every time it prints
        if args.json:
            steps = [] if best is None else [
                {"agent": s.agent, "action": s.label, "start": s.start, "duration": s.duration}
                for s in best.plan.steps]
            _print_json({
                "status": "solved" if best else "unsolved", "valid": best is not None,
                "makespan": best.makespan if best else None,
                "energy": best.energy if best else None, "cost": best.cost if best else None,
                "metric": best.metric if best else None, "actions": len(steps),
                "agents_used": len({s["agent"] for s in steps if s["agent"] is not None}),
                "generations": st.generation if st else 0,
                "evaluations": st.evaluations if st else 0,
                "seconds": round(seconds, 3), "search_seconds": None, "polish_seconds": None,
                "polish_evaluations": None, "polish_budget": None,
                "seed": args.seed, "stop_reason": "time limit", "objective": None,
                "durative": self.durative,
                "faults": [] if best else [f"no valid plan found: {why}"],
                "first_plan_seconds": None if best is None else round(self.records[0].seconds, 3),
                "improvements": [r.as_json() for r in self.records], "steps": steps})
        elif best is None:
            print(f"; no valid plan found: {why}")
            if self.phase == PHASE_COMPILING and self.compiler is not None:
                from planner.ga.sim.kernel import COMPILE_SECONDS
                print(f"; the search kernel goes on compiling in the background (process "
                      f"{self.compiler.pid}, first run only, about {COMPILE_SECONDS} s): "
                      "the next run uses it")
        else:
            metric = "" if best.metric is None else f", metric {best.metric:g}"
            summary = (f"; solved: {len(best.plan.steps)} actions, makespan {best.makespan:g}, "
                       f"cost {best.cost:.3f}, {st.generation if st else 0} generations, "
                       f"stopped: {limit} ({why}), {seconds:.2f} s, seed {args.seed}{metric}")
            if args.output:
                print(summary + f"; plan written to {args.output}")
            else:
                # a plan was reported, so the plans layer was imported whole long ago
                from planner.plans.planfile import format_plan

                print(summary)
                print(format_plan(best.plan), end="")
        return EXIT_OK if best is not None else EXIT_NEGATIVE


def _early_wall(argv: Sequence[str] | None, started: float) -> _SolveRun | None:
    """The wall of ``planner solve --time-limit S``, armed before the parser
    is built (that imports much of the project: seconds on a loaded
    machine), from a quick look at the words; None when they hold no solve
    with a usable limit (the parser then has its say)."""
    words = list(sys.argv[1:] if argv is None else argv)
    if not words or words[0] not in ("solve", "replan"):
        return None
    limit = None
    for i, word in enumerate(words):
        value = (word.split("=", 1)[1] if word.startswith("--time-limit=") else
                 words[i + 1] if word == "--time-limit" and i + 1 < len(words) else None)
        if value is not None:
            try:
                limit = float(value)
            except ValueError:
                return None
    if limit is None or not 0 < limit < float("inf"):
        return None
    run = _SolveRun if words[0] == "solve" else _ReplanRun
    return run(argparse.Namespace(time_limit=limit, json="--json" in words, output=None,
                                  seed=0), started)


def cmd_solve(args: argparse.Namespace) -> int:
    run = getattr(args, "wall", None)       # armed by main, before the parser was built
    if run is None:
        run = _SolveRun(args, getattr(args, "started", None) or time.monotonic())
    run.args = args
    collecting = gc.isenabled()
    try:
        return _solve(args, run)
    finally:
        run.close()     # whatever ended the run (bad input, Ctrl-C): the timer must not fire
        gc.unfreeze()   # (a caller from Python gets its collector back as it was)
        if collecting:
            gc.enable()


def _solve(args: argparse.Namespace, run: _SolveRun) -> int:
    from planner import api
    from planner.plans.planfile import format_plan, write_plan

    _check_front_options(args)
    _check_outputs(("-o", args.output), ("--gantt", args.gantt),
                   ("--front-plot", args.front_plot))
    _check_chart(args.gantt)
    _check_chart(args.front_plot)
    config = _ga_config(args)
    loaded = _load(args)
    # The wall's timer needs the GIL, which a full collection holds for as
    # long as it walks the heap (0.7-1.7 s a time on a 20 x 60 mission at
    # load): the parsed and grounded task, then what numba and the search make
    # before the first generation (on_generation), live to the end, so they
    # are put out of the collector's sight; under a wall nothing is collected
    # in between (below).
    gc.freeze()
    refusal = api.search_support(loaded)
    if refusal is not None:
        raise refusal
    run.durative = loaded.task.durative
    if loaded.unsolvable:
        return run.answer(lambda: _report_unsolvable(args, loaded))
    if loaded.task.num_actions:
        _prepare_search(args, run, loaded.task, config)
    progress = _Progress(config.generations, not args.quiet and not args.json
                         and sys.stderr.isatty(), durative=loaded.task.durative)
    if args.objective == "pareto":
        from planner.cli_front import solve_front

        return solve_front(args, run, loaded, config, progress)

    def on_plan(improvement) -> None:
        run.on_plan(improvement)
        progress.plan(improvement)

    def on_generation(generation: int, stats) -> None:
        run.on_generation(generation, stats)
        progress(generation, stats)

    if run.deadline is not None:
        gc.disable()            # until the first generation (run.on_generation)
    run.search_started = time.monotonic()
    try:
        outcome = api.solve(loaded, config, seed=args.seed, callback=on_generation,
                            on_plan=on_plan, deadline=run.deadline, started=run.started)
    finally:
        progress.close()
    run.phase = PHASE_FINISHING
    if outcome.solved and args.gantt:
        from planner.report import gantt

        gantt(loaded.task, outcome.scheduled, args.gantt, energy_fluent=config.energy_fluent,
              agent_type=config.agent_type, title=f"{loaded.task.problem_name}: genetic planner")

    def output() -> int:
        if outcome.solved and args.output:
            write_plan(outcome.scheduled, args.output)
        _print_solved(args, outcome, loaded, format_plan, time.monotonic() - run.started)
        return EXIT_OK if outcome.solved else EXIT_NEGATIVE

    return run.answer(output)


def _prepare_search(args: argparse.Namespace, run: _SolveRun, task, config) -> None:
    """Before a search (solve's, replan's): the population checked against
    the memory, and the kernel compiled, under a time limit by a child
    process that outlives the run (:func:`_compile_in_background`)."""
    from planner.ga.search.memory import check_memory, cost_note
    from planner.ga.sim import kernel

    run.phase = PHASE_STARTING
    check_memory(task, config)
    note = cost_note(task, config)
    if note is not None:
        hint = "; --population fewer, or --time-limit to bound the run" \
            if run.deadline is None else ""
        print(f"planner: {note}{hint}", file=sys.stderr, flush=True)
    _say_if_compiling()
    run.phase = PHASE_SEARCHING if kernel.in_cache() else PHASE_COMPILING
    if run.phase == PHASE_COMPILING and run.deadline is not None:
        run.compiler = _compile_in_background(args)
        while not kernel.in_cache() and run.compiler.poll() is None:
            time.sleep(0.2)     # (if the child failed, the compile happens here)
        run.phase = PHASE_SEARCHING


def _check_outputs(*options: tuple[str, str | None]) -> None:
    """Every output file given (option, path) can be written: checked before
    any work, so that a missing folder does not cost the user the search."""
    from planner.fileio import check_output

    for option, path in options:
        if path:
            check_output(path, option)


def _check_chart(path: str | None) -> None:
    """A chart option's file name (and matplotlib) is checked before the
    search, so a typo does not cost the user the whole run."""
    if path:
        from planner.report.gantt import chart_target

        chart_target(path)


def _check_front_options(args: argparse.Namespace) -> None:
    """The front's options need ``--objective pareto``."""
    if args.objective == "pareto":
        return
    for name in ("objectives", "front_size", "front_plot", "weighted_points"):
        if getattr(args, name) is not None:
            raise OptionError(f"--{name.replace('_', '-')} needs --objective pareto")


def _print_solved(args: argparse.Namespace, outcome, loaded, format_plan,
                  seconds: float) -> None:
    """The answer of ``planner solve``: JSON, or the summary line and the
    plan; ``seconds`` since the process started, as the anytime plans'."""
    ev = outcome.evolution
    if args.json:
        _print_json(_solve_json(outcome, loaded, seconds))
        return
    summary = (f"; {'solved' if outcome.solved else 'no valid plan found'}: "
               f"{len(outcome.scheduled.steps)} actions, "
               f"makespan {outcome.validation.makespan:g}, cost {outcome.cost:.3f}, "
               f"{ev.generations} generations, stopped: {ev.stop_phrase}, {seconds:.2f} s, "
               f"seed {outcome.seed}")
    summary += _energy_text(ev, outcome.energy)
    if ev.polish_limited:
        summary += f", polish stopped at its budget of {_count(ev.polish_budget)} evaluations"
    if outcome.solved:
        if outcome.validation.metric is not None:
            summary += f", metric {outcome.validation.metric:g}"
        if args.output:
            print(summary + f"; plan written to {args.output}")
        else:
            print(summary)
            print(format_plan(outcome.scheduled), end="")
    else:
        print(summary)
        for line in _faults(outcome):
            print("; " + line)


def cmd_gantt(args: argparse.Namespace) -> int:
    from planner.plans.planfile import read_plan
    from planner.report import gantt

    loaded = _load(args)
    plan = read_plan(args.plan)
    result = loaded.validate(plan)
    if not result.valid:
        print(f"warning: the plan is not valid: {result.message}", file=sys.stderr)
    title = args.title or f"{loaded.task.problem_name}: {Path(args.plan).name}"
    path = gantt(loaded.task, plan, args.output, energy_fluent=args.energy_fluent,
                 agent_type=args.agent_type, title=title)
    print(f"wrote {path}")
    return EXIT_OK


# ------------------------------------------------------------------ replan
class _ReplanRun(_SolveRun):
    """``planner replan``'s wall: :class:`_SolveRun`'s, answering as a
    re-plan does (the state file is on disk once the search started:
    :attr:`state_written`)."""

    execution = None            # the plans.execute.Execution at T, once known
    state_written = False

    def _answer_at_the_wall(self) -> int:
        """The re-plan's answer at the wall (imports nothing, as solve's)."""
        args, ex = self.args, self.execution
        best = self.records[-1] if self.records else None
        at = getattr(args, "at", None)
        state = getattr(args, "state_out", None) if self.state_written else None
        why = f"the time limit of {args.time_limit:g} s came while {self.phase}"
        seconds = time.monotonic() - self.started
        if args.json:
            _print_json({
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
                "message": f"stopped: {why}" if best else f"no valid plan found: {why}",
                "notes": []})
        elif best is None:
            print(f"; no valid plan found: {why}")
            if self.phase == PHASE_COMPILING and self.compiler is not None:
                from planner.ga.sim.kernel import COMPILE_SECONDS
                print(f"; the search kernel goes on compiling in the background (process "
                      f"{self.compiler.pid}, first run only, about {COMPILE_SECONDS} s): "
                      "the next run uses it")
        else:
            summary = (f"; re-planned at {at:g}: {len(ex.finished)} done, {len(ex.running)} "
                       f"{'aborted' if ex.aborted else 'running'}, {len(ex.remaining)} "
                       f"remaining; {len(best.plan.steps)} actions, makespan "
                       f"{best.makespan:g} from the state (time 0 = {at:g}), stopped: {why}, "
                       f"{seconds:.2f} s, first valid plan at {self.records[0].seconds:.2f} s")
            if state:
                summary += f"; state written to {state}"
            if args.output:
                print(summary + f"; plan written to {args.output}")
            else:
                from planner.plans.planfile import format_plan

                print(summary)
                print(format_plan(best.plan), end="")
        return EXIT_OK if best is not None else EXIT_NEGATIVE


def cmd_replan(args: argparse.Namespace) -> int:
    """Re-plan at --at: the state at T (--state-out), the new plan (-o), with
    times counted from that state (0 = T), as VAL checks it against the state.
    ``--time-limit`` is the same wall for the whole process as solve's."""
    run = getattr(args, "wall", None)       # armed by main, before the parser was built
    if run is None:
        run = _ReplanRun(args, getattr(args, "started", None) or time.monotonic())
    run.args = args
    collecting = gc.isenabled()
    try:
        return _replan(args, run)
    finally:
        run.close()
        gc.unfreeze()
        if collecting:
            gc.enable()


def _replan(args: argparse.Namespace, run: _ReplanRun) -> int:
    from planner import api
    from planner.fileio import write_text_atomic
    from planner.pddl.event import read_event
    from planner.plans.planfile import format_plan, read_plan, write_plan

    _check_outputs(("-o", args.output), ("--state-out", args.state_out),
                   ("--gantt", args.gantt))
    _check_chart(args.gantt)
    config = _ga_config(args)
    loaded = _load(args)
    gc.freeze()                 # as solve does: the wall's timer needs the GIL
    plan = read_plan(args.plan)
    event = read_event(args.event) if args.event else None
    run.durative = loaded.task.durative
    progress = _Progress(config.generations, False)    # made when a search starts

    def before_search(execution, state, text: str) -> None:
        nonlocal progress
        run.execution = execution
        if state.task.num_actions:      # (a population refused: no state file either)
            _prepare_search(args, run, state.task, config)
        if args.state_out:
            with run.lock:
                if run.answered:
                    return
                write_text_atomic(args.state_out, text)
                run.state_written = True
        progress = _Progress(config.generations, not args.quiet and not args.json
                             and sys.stderr.isatty(), durative=state.task.durative)
        if run.deadline is not None:
            gc.disable()        # until the first generation (run.on_generation)
        run.search_started = time.monotonic()

    def on_plan(improvement) -> None:
        run.on_plan(improvement)
        progress.plan(improvement)

    def on_generation(generation: int, stats) -> None:
        run.on_generation(generation, stats)
        progress(generation, stats)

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
    _print_warnings(args, [w for w in outcome.state.warnings if str(w) not in seen])
    if outcome.solved and args.gantt:
        from planner.report.replan_chart import replan_gantt

        replan_gantt(loaded.task, plan, outcome.state.task, outcome.scheduled, args.at,
                     args.gantt, title=f"{loaded.task.problem_name}: re-planned at {args.at:g}")
    return run.answer(lambda: _print_replanned(args, outcome, write_text_atomic, write_plan,
                                               format_plan))


def _print_replanned(args: argparse.Namespace, outcome, write_text_atomic, write_plan,
                     format_plan) -> int:
    """The answer of ``planner replan``: the files, then JSON or the summary
    line and the plan; the exit status."""
    if args.state_out:
        write_text_atomic(args.state_out, outcome.state_text)
    if outcome.solved and args.output:
        write_plan(outcome.scheduled, args.output)
    ex = outcome.execution
    how = ("unchanged: the remaining steps are still valid" if outcome.unchanged else
           "re-planned" if outcome.solved else "no valid plan found")
    if args.json:
        _print_json({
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
    else:
        for note in outcome.notes:     # e.g. T after the plan's end
            print("; " + note)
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
            print(summary)
            print(format_plan(outcome.scheduled), end="")
    return EXIT_OK if outcome.solved else EXIT_NEGATIVE


# ------------------------------------------------------------------ parser
def _add_files(p: argparse.ArgumentParser, plan: bool = False) -> None:
    p.add_argument("domain", help="PDDL domain file")
    p.add_argument("problem", help="PDDL problem file")
    p.add_argument("--verbose", action="store_true",
                   help="also print the notes on the files (such as domain actions no object "
                        "of this problem takes part in; 'planner ground' always does)")
    if plan:
        p.add_argument("plan", help="plan file (IPC format, sequential or temporal)")
        p.add_argument("--tolerance", type=t.float_range(positive=True), default=0.01,
                       help="minimum separation of interfering happenings (VAL's default 0.01)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="planner",
        description="A PDDL-driven genetic planner: ground, validate, explain and solve.")
    parser.add_argument("--version", action="version", version=f"planner {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("ground", help="parse and ground a problem, print its size")
    _add_files(p)
    p.add_argument("--list", action="store_true", help="print every grounded action")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--max-actions", type=t.int_range(1), default=2_000_000,
                   help="stop with an error when grounding exceeds this many actions")
    p.set_defaults(func=cmd_ground)

    p = sub.add_parser("validate", help="check a plan (exit 0 valid, 1 invalid, 2 bad input)")
    _add_files(p, plan=True)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("explain", help="step-by-step trace of a plan, for learning STRIPS")
    _add_files(p, plan=True)
    p.set_defaults(func=cmd_explain)

    p = sub.add_parser("solve", help="search a plan with the genetic planner "
                                     "(exit 0 plan found, 1 none, 2 bad input)")
    _add_files(p)
    p.add_argument("-o", "--output", help="write the validated plan here (else to stdout)")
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
    p.add_argument("--objective", choices=["auto", "makespan", "energy", "weighted", "pareto"],
                   help="what to minimise (default auto: from the problem's :metric); "
                        "pareto: a front of plans, written as PLAN-1, PLAN-2, ...")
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
                   help="separation of interfering happenings in the schedule (default 0.01)")
    p.add_argument("--gantt", metavar="FILE", help="draw the plan's Gantt chart (.png or .svg)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser("gantt", help="draw a plan's Gantt chart with battery levels")
    _add_files(p, plan=True)
    p.add_argument("-o", "--output", required=True, help="the chart file (.png or .svg)")
    p.add_argument("--agent-type", help="the type whose objects are the agents (default inferred)")
    p.add_argument("--energy-fluent", help="the per-agent energy fluent (default: battery, energy, "
                                           "fuel or charge when the task has one)")
    p.add_argument("--title", help="the chart's title (default: the problem's name and "
                                   "the plan file's)")
    p.set_defaults(func=cmd_gantt)

    p = sub.add_parser("replan", help="re-plan a running mission at time T after an event "
                                      "(exit 0 plan, 1 none, 2 bad input)")
    _add_files(p, plan=True)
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
    p.add_argument("--seed", type=t.SEED, default=0, help="random seed (default 0)")
    p.add_argument("--population", type=t.POPULATION, help="individuals (default 200)")
    p.add_argument("--generations", type=t.GENERATIONS, help="generations (default 500)")
    p.add_argument("--time-limit", type=t.SECONDS,
                   help="seconds for the whole run at most (parsing to the written plan): "
                        "the best valid plan so far when it comes, else exit 1")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    for name in ("objective", "agent_type", "inactive_genes", "elite", "operators", "patience",
                 "target_cost", "w_time", "w_energy", "w_agents", "energy_fluent", "epsilon",
                 "threads"):
        p.set_defaults(**{name: None})
    p.set_defaults(func=cmd_replan)

    from planner.compare.cli import add_compare_parsers
    from planner.experiments.cli import add_experiment_parsers

    add_compare_parsers(sub)
    add_experiment_parsers(sub)

    return parser


def main(argv: Sequence[str] | None = None, *, started: float | None = None) -> int:
    """The command line.  ``started`` (``time.monotonic()``) is when the
    clock of ``--time-limit`` starts: by default the process's start for
    the command line (``argv`` None), now for a call from Python (a wrapper
    that is the process, as bench/solve_child.py is, passes
    :func:`process_start`)."""
    if started is None:
        started = process_start() if argv is None else time.monotonic()
    wall = _early_wall(argv, started)
    try:
        args = build_parser().parse_args(argv)
    except BaseException:       # bad options (SystemExit), Ctrl-C: no wall any more
        if wall is not None:
            wall.close()
        raise
    if wall is not None and args.time_limit != wall.args.time_limit:
        wall.close()            # (an abbreviated option: cmd_solve arms its own)
        wall = None
    args.started, args.wall = started, wall
    code = _run(args)
    if argv is None and args.command in ("solve", "replan"):
        # the answer is out (a plan file is renamed into place, closed): skip the
        # interpreter's teardown, which a time limit would have to count too
        # (seconds on a loaded machine, after numba and the search)
        _exit_now(code)
    return code


def _run(args: argparse.Namespace) -> int:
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


def _exit_now(code: int) -> None:
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except OSError:      # a closed pipe: nothing more can be said
        pass
    os._exit(code)


if __name__ == "__main__":
    sys.exit(main())
