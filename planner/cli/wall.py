"""``--time-limit``: what a run has reported so far, and its hard wall.

The wall is armed before the parser is built
(:func:`planner.cli.entry.early_wall`: building it imports much of the
project), from a quick look at the words; the timer, the collector and the
immediate exit are :mod:`planner.process`'s.  ``planner replan``'s wall
answers in its own words (:class:`planner.cli.replan.ReplanRun`).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Callable

from planner import process
from planner.cli.answer import SolveAnswer, print_answer
from planner.cli.common import EXIT_NEGATIVE, EXIT_OK
from planner.fileio import remove_unfinished   # here: the timer thread must import nothing

PHASE_LOADING = "starting (imports, parsing, grounding)"
PHASE_STARTING = "loading the search kernel"
PHASE_COMPILING = "compiling the search kernel"
PHASE_SEARCHING = "searching"
PHASE_FINISHING = "polishing, scheduling and validating the final plan"


class SolveRun:
    """What ``planner solve`` has reported so far, and its hard time limit.

    Every valid plan the anytime search reports is written to ``-o`` at once
    (atomically) and kept in :attr:`records`.  With ``--time-limit S`` a
    :class:`planner.process.Wall` fires at S seconds after the process
    started: unless the run has answered by then (it is given up to
    :data:`GRACE` more seconds when a valid plan exists: it is most likely
    validating its final one), the timer removes any output file still
    being written, prints the answer for the best plan already validated
    (exit 0) or says that none was found and in which phase the time ran
    out (exit 1), and ends the process.  That is how the limit also bounds
    what cannot be interrupted, such as the first run's compile of the
    kernel (made by a child process that outlives this one,
    :func:`compile_in_background`, so that it is not lost).
    """

    GRACE = 0.5

    def __init__(self, args: argparse.Namespace, started: float) -> None:
        self.args, self.started = args, started
        self.records: list = []          # the PlanImprovements reported, best last
        self.stats = None                # the last GenerationStats
        self.phase = PHASE_LOADING
        self.search_started: float | None = None
        self.durative = False
        self.compiler = None             # the child compiling the kernel, if any
        deadline = None if args.time_limit is None else started + args.time_limit
        self.wall = process.Wall(deadline, self._at_the_wall, grace=lambda: bool(self.records),
                                 grace_seconds=self.GRACE)

    @property
    def deadline(self) -> float | None:
        """The wall, a ``time.monotonic()`` instant (None: no limit)."""
        return self.wall.deadline

    def on_plan(self, improvement) -> None:
        """A better valid plan: write it to ``-o`` now, so that a killed run
        leaves it behind."""
        from planner.plans.planfile import write_plan

        with self.wall.lock:
            if self.wall.answered:
                return
            if self.args.output:
                write_plan(improvement.plan, self.args.output)
            self.records.append(improvement)

    def on_generation(self, generation: int, stats) -> None:
        if self.stats is None:      # the first: see solve._solve
            process.resume_collector()
        self.stats = stats
        self.phase = PHASE_FINISHING if stats.phase == "polish" else PHASE_SEARCHING

    def answer(self, output: Callable[[], int]) -> int:
        """Give the final answer (``output`` writes it and returns the exit
        status), unless the time limit has already answered."""
        return self.wall.answer(output)

    def cancel(self) -> None:
        """Stop the timer (the run has answered)."""
        self.wall.cancel()

    def close(self) -> None:
        """The run is over, answered or not: the timer does nothing now."""
        self.wall.close()

    def _at_the_wall(self) -> int:
        remove_unfinished()
        return self._answer_at_the_wall()

    def why(self) -> str:
        """Why the run stopped, at the wall: the limit and the phase."""
        return f"the time limit of {self.args.time_limit:g} s came while {self.phase}"

    def _answer_at_the_wall(self) -> int:
        """Print the answer at the wall; the exit status.  (It imports
        nothing: the main thread may be importing the same modules, which
        another thread would see half made.)"""
        args, st = self.args, self.stats
        best = self.records[-1] if self.records else None
        seconds = time.monotonic() - self.started   # the origin of every time it prints
        if best is None and not args.json:
            print(f"; no valid plan found: {self.why()}")
            self.compiling_note()
            return EXIT_NEGATIVE
        answer = SolveAnswer(
            solved=best is not None, steps=tuple(best.plan.steps) if best else (),
            makespan=best.makespan if best else None, energy=best.energy if best else None,
            cost=best.cost if best else None, metric=best.metric if best else None,
            generations=st.generation if st else 0, evaluations=st.evaluations if st else 0,
            search_seconds=None, polish_seconds=None, polish_evaluations=None,
            polish_budget=None, polish_limited=False, seed=args.seed,
            stop_reason="time limit",
            stop_phrase=f"time limit of {args.time_limit:g} s ({self.why()})",
            objective=None, durative=self.durative,
            faults=() if best else (f"no valid plan found: {self.why()}",),
            improvements=tuple(self.records))
        print_answer(answer, best.plan if best else None, json=args.json, output=args.output,
                     seconds=seconds)
        return EXIT_OK if best is not None else EXIT_NEGATIVE

    def compiling_note(self) -> None:
        """At the wall while compiling: the child goes on compiling."""
        if self.phase == PHASE_COMPILING and self.compiler is not None:
            from planner.ga.sim.kernel import COMPILE_SECONDS   # loaded: the phase says so
            print(f"; the search kernel goes on compiling in the background (process "
                  f"{self.compiler.pid}, first run only, about {COMPILE_SECONDS} s): "
                  "the next run uses it")


def run_walled(args: argparse.Namespace, make: "type[SolveRun]",
               body: "Callable[[argparse.Namespace, SolveRun], int]") -> int:
    """Run a walled command's ``body`` with its run: the one ``main`` armed
    before the parser was built, else a new ``make(args, start)``; the
    collector restored and the timer closed whatever ends the run (bad
    input, Ctrl-C), so that it cannot fire afterwards."""
    run = getattr(args, "wall", None)
    if run is None:
        run = make(args, getattr(args, "started", None) or time.monotonic())
    run.args = args
    with process.collector_restored():
        try:
            return body(args, run)
        finally:
            run.close()


def say_if_compiling() -> None:
    """One line on stderr before a search that must compile the kernel first
    (a fresh install, a new numba): otherwise the first run sits silent at 0."""
    from planner.ga.sim import kernel

    if not kernel.in_cache():
        # the figure is an idle machine's: under load the compile takes several times it
        print("planner: compiling the search kernel (first run only, about "
              f"{kernel.COMPILE_SECONDS} s on two idle cores, longer on a busy machine)",
              file=sys.stderr, flush=True)


def compile_in_background(args: argparse.Namespace):
    """Start a child process that compiles the search kernel into numba's
    cache (a one-generation solve of the same files, detached so that it
    outlives this process): under a time limit the first run waits for it
    rather than compiling itself, so that a compile the wall cuts short
    still completes and the next run finds it cached."""
    cmd = [sys.executable, "-m", "planner", "solve", args.domain, args.problem, "--quiet",
           "--generations", "1", "--population", "10"]
    if args.agent_type:
        cmd += ["--agent-type", args.agent_type]
    return process.start_detached(cmd)


def prepare_search(args: argparse.Namespace, run: SolveRun, task, config) -> None:
    """Before a search (solve's, replan's): the population checked against
    the memory (and announced when a generation would be slow), and the
    kernel compiled, under a time limit by a child process that outlives
    the run (:func:`compile_in_background`)."""
    from planner.ga.search.memory import check_memory, cost_note
    from planner.ga.sim import kernel

    run.phase = PHASE_STARTING
    note = cost_note(config, check_memory(task, config))
    if note is not None:
        hint = "; --population fewer, or --time-limit to bound the run" \
            if run.deadline is None else ""
        print(f"planner: {note}{hint}", file=sys.stderr, flush=True)
    say_if_compiling()
    run.phase = PHASE_SEARCHING if kernel.in_cache() else PHASE_COMPILING
    if run.phase == PHASE_COMPILING and run.deadline is not None:
        run.compiler = compile_in_background(args)
        process.wait_for(kernel.in_cache, run.compiler)
        run.phase = PHASE_SEARCHING
