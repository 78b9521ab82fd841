"""The first plan's search alone on a task (issue 24's probe): a
``Constructor`` built as the run builds it, then ``FirstPlanSearch`` (the
climb, then the lazy and the novelty search in turns) until a plan or a
state budget; prints the states evaluated, the CPU seconds and the plan's
length.

    python bench/probe_first_plan.py DOMAIN PROBLEM [--states 20000] [--no-novelty]
"""

from __future__ import annotations

import argparse
import time

from planner import api
from planner.ga import GAConfig
from planner.ga.heuristics.best_first import FirstPlanSearch
from planner.ga.heuristics.construct import Constructor, missed
from planner.ga.sim.fitness import evaluate, prepare


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("domain")
    ap.add_argument("problem")
    ap.add_argument("--states", type=int, default=20000)
    ap.add_argument("--no-novelty", dest="novelty", action="store_false",
                    help="the lazy search alone after the climb")
    args = ap.parse_args()
    loaded = api.load(args.domain, args.problem)
    model = prepare(loaded.task, GAConfig())
    task = model.task
    con = Constructor(model.compiled, model.encoding, task.goal[0].pos,
                      task if model.ext is not None else None, task, model.eps)
    t0 = time.process_time()
    search = FirstPlanSearch(con, novelty=args.novelty)
    steps = search.step(args.states)
    cpu = time.process_time() - t0
    climb = search.climb
    print(f"actions {con.A} facts {con.F}")
    print(f"climb: {climb.evaluated} states, best {climb.best}, failed {climb.failed}")
    if search.search is not None:
        print(f"lazy: {search.search.evaluated} states, best {search.search.best}, "
              f"goal atoms left {search.search.best_left}")
    if search.novelty is not None:
        print(f"novelty: {search.novelty.evaluated} states")
    if steps is None:
        print(f"no plan in {search.evaluated} states, {cpu:.1f} s CPU")
        return
    feasible = bool(evaluate(model, con.chromosome(steps)[None, :]).feasible[0])
    print(f"plan of {len(steps)} steps in {search.evaluated} states, {cpu:.1f} s CPU, "
          f"missed {missed(con, steps)}, feasible {feasible}")


if __name__ == "__main__":
    main()
