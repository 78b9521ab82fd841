"""Warm against cold re-planning: seconds to the first valid re-plan (not a test).

    python bench/bench_replan.py                      # the case study, 3 events, 3 seeds
    python bench/bench_replan.py --at 1400 --seeds 1 2 3 4 5
    python bench/bench_replan.py --generated 8 24     # a generated 8-AUV, 24-task mission
    python bench/bench_replan.py --up 20              # the UP engine, satellite-time-simple 20

For each event (``problems/underwater/events``: auv-lost, battery-low,
new-target) the case-study plan (``problems/underwater/case-study.plan``,
or for ``--generated`` the mission's witness plan, with an AUV lost and a new
image target) is re-planned
at ``--at`` once per seed in each of these ways:

- *warm* (``planner.api.replanning.replan``): the old task restated for the state
  when the event adds no object (``planner/grounding/restate.py``), extended
  by the bindings of the new objects when it adds some
  (``planner/grounding/extend.py``), its kernel arrays kept from an earlier re-plan of the
  same loaded problem (the warm-up), the old plan's remaining steps and
  their repair evaluated first;
- *warm1*: the same, with nothing kept (the first re-plan of a loaded
  problem, as one ``planner replan`` command runs: the arrays compiled);
- *cold* (``warm=False``): the written state file parsed back, grounded
  and searched from the random and constructed start of ``planner solve``;
- *cold-r* (``warm=False, reuse=True``): the restated task without seeds
  (what the reuse alone gives).

Reported: the
seconds from the call's start (state, grounding, search, scheduling,
validation) to the first valid plan, wall and the CPU time of that interval
(``time.process_time`` of the process, measured at the plan's report), the
generation that found it, and the final makespans; medians over the seeds.
The search stops at its first valid plan (``stop_when_feasible``), as only
the first is measured.  A warm-up re-plan compiles/loads the kernel first,
and one per event, just before its runs, leaves *warm* what an earlier
re-plan keeps (the kernel's arrays; for a new object, the last extension).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner import api  # noqa: E402
from planner.ga import GAConfig  # noqa: E402
from planner.pddl.event import parse_event, read_event  # noqa: E402
from planner.plans.planfile import read_plan  # noqa: E402
from planner.api.replanning import replan  # noqa: E402

EVENTS = ROOT / "problems" / "underwater" / "events"


def _generated(agents: int, tasks: int, tmp: Path):
    """A random mission (seed 1) and its witness plan (planner/generate.py)."""
    import numpy as np

    from planner.generate import mission_pddl, random_mission, witness_plan
    from planner.plans.planfile import parse_plan

    mission = random_mission(agents, tasks, rng=np.random.default_rng(1))
    prob = tmp / f"gen-{agents}x{tasks}.pddl"
    prob.write_text(mission_pddl(mission))
    loaded = api.load(ROOT / "domains" / "underwater.pddl", prob)
    plan = parse_plan(witness_plan(mission), "witness")
    assert loaded.validate(plan).valid
    auv = sorted(n for n, types in loaded.task.objects if "auv" in types)[1]
    events = {"auv-lost": parse_event(
        f"(:event (not (motion-free {auv})) (not (acoustic-free {auv})) "
        f"(not (payload-free {auv})) (:remove-goal (at {auv} base) (status-reported {auv})))", "auv-lost")}
    # as problems/underwater/events/new-target.pddl: a new object to image and report
    site = sorted(n for n, types in loaded.task.objects if "location" in types and n != "base")[2]
    events["new-target"] = parse_event(
        f"(:event (:objects poi-new - poi) (poi-at poi-new {site}) (= (image-time poi-new) 100) "
        f"(= (data-size poi-new) 160) (:add-goal (imaged poi-new) (data-sent poi-new)))",
        "new-target")
    return loaded, plan, events


def _up(instance: int, seeds: list[int]) -> None:
    """The unified-planning engine's replan, first call against the next ones
    (the engine keeps the loaded task, planner/compare/engine.py): a
    benchmark instance of satellite-time-simple (``PLANNER_BENCHMARKS``)
    solved, then re-planned at half its makespan after every instrument
    lost its calibration; CPU seconds of the whole call (the problem written
    by UP's writer, loaded or not, re-planned), per seed a fresh engine."""
    import os
    import tempfile

    import unified_planning as up
    from unified_planning.io import PDDLReader

    from planner.compare.engine import GeneticPlanner

    up.environment.get_environment().credits_stream = None
    benchmarks = os.environ.get("PLANNER_BENCHMARKS", ROOT.parent / "shared" / "benchmarks")
    folder = Path(benchmarks) / "satellite-time-simple"
    problem = PDDLReader().parse_problem(str(folder / "domain.pddl"),
                                         str(folder / "instances" / f"instance-{instance}.pddl"))
    event = Path(tempfile.mkdtemp(prefix="bench-replan-")) / "decalibrated.pddl"
    event.write_text("(:event " + " ".join(
        f"(not (calibrated {o.name}))" for o in problem.all_objects
        if o.type.name == "instrument") + ")")
    first, later = [], []
    for seed in seeds:
        engine = GeneticPlanner(seed=seed, population=60, stop_when_feasible=True, polish=False)
        plan = engine.solve(problem).plan
        at = max(float(t) + float(d or 0) for t, _, d in plan.timed_actions) / 2
        engine._kept.clear()                     # the first replan loads the problem
        for k in range(3):
            cpu0 = time.process_time()
            result = engine.replan(problem, plan, at, event=event)
            assert result.status.name == "SOLVED_SATISFICING", result
            (first if k == 0 else later).append(time.process_time() - cpu0)
    print(f"UP engine replan, satellite-time-simple {instance}, seeds {seeds}: CPU s "
          f"first {statistics.median(first):.3f}, next {statistics.median(later):.3f} "
          "(medians)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--at", type=float, default=None, help="default: half the makespan")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--population", type=int, default=100)
    ap.add_argument("--generated", type=int, nargs=2, metavar=("AGENTS", "TASKS"))
    ap.add_argument("--up", type=int, metavar="INSTANCE",
                    help="the UP engine's first and next replans instead")
    args = ap.parse_args()
    if args.up:
        _up(args.up, args.seeds)
        return
    if args.generated:
        import tempfile
        tmp = Path(tempfile.mkdtemp(prefix="bench-replan-"))
        loaded, plan, events = _generated(*args.generated, tmp)
    else:
        loaded = api.load(ROOT / "domains" / "underwater.pddl",
                          ROOT / "problems" / "underwater" / "case-study.pddl")
        plan = read_plan(ROOT / "problems" / "underwater" / "case-study.plan")
        events = {p.stem: read_event(p) for p in sorted(EVENTS.glob("*.pddl"))}
    makespan = max(s.start + s.duration for s in plan.steps)
    at = args.at if args.at is not None else round(makespan / 2, 3)
    config = GAConfig(population=args.population, stop_when_feasible=True, polish=False)
    replan(loaded, plan, at, event=next(iter(events.values())), config=config, seed=0)  # warm-up
    print(f"re-planning at {at:g} of a plan of makespan {makespan:g}, population "
          f"{args.population}, seeds {args.seeds}")
    print(f"{'event':12} {'start':6} {'wall s':>7} {'cpu s':>6} {'gen':>4} {'makespan':>9}")
    from planner.grounding.restate import forget

    modes = (("warm", dict(warm=True), False), ("warm1", dict(warm=True), True),
             ("cold", dict(warm=False), False), ("cold-r", dict(warm=False, reuse=True), False))
    for name, event in events.items():
        replan(loaded, plan, at, event=event, config=config, seed=0)   # what warm finds kept
        for label, how, fresh in modes:
            walls, cpus, gens, spans = [], [], [], []
            for seed in args.seeds:
                if fresh:
                    forget(loaded.task)
                cpu0 = time.process_time()
                marks = []
                out = replan(loaded, plan, at, event=event, config=config, seed=seed,
                             on_plan=lambda i: marks.append(time.process_time()), **how)
                if out.unchanged:
                    walls.append(out.seconds)
                    cpus.append(time.process_time() - cpu0)
                    gens.append(0)
                    spans.append(out.validation.makespan)
                    continue
                if out.first_plan_seconds is None:
                    continue
                walls.append(out.first_plan_seconds)
                cpus.append((marks[0] if marks else time.process_time()) - cpu0)
                gens.append(out.search.improvements[0].generation)
                spans.append(out.validation.makespan)
            if not walls:
                print(f"{name:12} {label:6} no plan")
                continue
            tag = " (unchanged)" if out.unchanged else ""
            tag += "" if out.state.task.actions is not loaded.task.actions else " (restated)"
            print(f"{name:12} {label:6} {statistics.median(walls):7.2f} "
                  f"{statistics.median(cpus):6.2f} {statistics.median(gens):4.0f} "
                  f"{statistics.median(spans):9.1f}{tag}")

if __name__ == "__main__":
    main()
