"""Issue 13's measure of the Pareto front on the case study (not a test).

    python bench/bench_pareto.py [--seeds 4 5 6] [--population 100] [--generations 400]
                                 [--weighted-generations 500] [--jobs 1] [--plot FILE]

For each seed: five weighted-sum runs (``--objective weighted``, weight
pairs 1:0, 0.75:0.25, 0.5:0.5, 0.25:0.75, 0:1, population P, 500
generations each) and one Pareto run (``--objective pareto``, population P,
400 generations: about the five runs' CPU time together, printed), all
with ``--energy-fluent battery`` (energy = the batteries' drain, kJ; the
default, the sum of durations, hardly conflicts with the makespan).
Printed: the front's plans (each checked by the project's validator and by
VAL), the five weighted plans and whether some front plan dominates or
equals each, and the hypervolumes (the front's, the five plans' together,
each plan's alone) with a common reference point 10 % beyond the worst
value.  ``--plot`` draws the first seed's front with the five points
(docs/pareto-front.png).
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from bench_acceptance import DOMAIN, PROBLEM, _val  # noqa: E402

from planner import api  # noqa: E402
from planner.api import front as fr  # noqa: E402
from planner.ga import GAConfig  # noqa: E402
from planner.plans.planfile import format_plan  # noqa: E402

NAMES = ("makespan", "energy")


def _weighted(args: tuple[int, int, int]) -> dict:
    seed, population, generations = args
    loaded = api.load(DOMAIN, PROBLEM)
    config = GAConfig(population=population, generations=generations, energy_fluent="battery")
    cpu = time.process_time()
    pts = fr.weighted_points(loaded, config, NAMES, fr.DEFAULT_WEIGHTS, seed=seed)
    cpu = time.process_time() - cpu
    val = [_val(PROBLEM, format_plan(p.plan)) if p.plan is not None else False for p in pts]
    return dict(points=[(p.w_time, p.w_energy, p.values, p.seconds) for p in pts], cpu=cpu,
                val=val)


def _pareto(args: tuple[int, int, int]) -> dict:
    seed, population, generations = args
    loaded = api.load(DOMAIN, PROBLEM)
    config = GAConfig(population=population, generations=generations, energy_fluent="battery")
    cpu = time.process_time()
    out = fr.solve_front(loaded, config, NAMES, seed=seed)
    cpu = time.process_time() - cpu
    return dict(front=[p.values for p in out.plans], cpu=cpu, seconds=out.search.seconds,
                polish=out.search.polish_seconds, dropped=out.dropped,
                val=[_val(PROBLEM, format_plan(p.plan)) for p in out.plans])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="+", default=[4, 5, 6])
    ap.add_argument("--population", type=int, default=100)
    ap.add_argument("--generations", type=int, default=400, help="of the Pareto run")
    ap.add_argument("--weighted-generations", type=int, default=500, help="of each weighted run")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--plot", metavar="FILE", help="draw the first seed's front and points")
    a = ap.parse_args()
    jobs_w = [(s, a.population, a.weighted_generations) for s in a.seeds]
    jobs_p = [(s, a.population, a.generations) for s in a.seeds]
    with ProcessPoolExecutor(a.jobs) as ex:
        fw = [ex.submit(_weighted, j) for j in jobs_w]
        fp = [ex.submit(_pareto, j) for j in jobs_p]
        weighted = [f.result() for f in fw]
        fronts = [f.result() for f in fp]
    covered_all = 0
    for seed, w, p in zip(a.seeds, weighted, fronts):
        print(f"seed {seed}: Pareto run cpu {p['cpu']:.1f} s (wall {p['seconds']:.1f} s, final "
              f"polish {p['polish']:.1f} s); five weighted runs cpu {w['cpu']:.1f} s together")
        for k, (v, ok) in enumerate(zip(p["front"], p["val"])):
            print(f"  front {k + 1}: makespan {v[0]:9.3f}  energy {v[1]:9.3f}  VAL {ok}")
        if p["dropped"]:
            print(f"  ({p['dropped']} front plans refused by the validator)")
        pts = [x for x in w["points"] if x[2] is not None]
        cmp = fr.comparison(p["front"], [x[2] for x in pts])
        for (wt, we, v, secs), cov, hv, ok in zip(pts, cmp["covered"], cmp["point_hypervolumes"],
                                                  w["val"]):
            print(f"  weighted {wt:g}:{we:g}: makespan {v[0]:9.3f}  energy {v[1]:9.3f}  VAL {ok}"
                  f"  hypervolume {hv:.4g}  dominated or equalled by the front: {cov}")
        covered_all += sum(cmp["covered"])
        print(f"  hypervolume (reference {cmp['reference'][0]:.1f}, {cmp['reference'][1]:.1f}): "
              f"front {cmp['front_hypervolume']:.4g}, five weighted plans together "
              f"{cmp['points_hypervolume']:.4g} (ratio "
              f"{cmp['front_hypervolume'] / max(cmp['points_hypervolume'], 1e-12):.3f})")
    n = sum(len([x for x in w["points"] if x[2] is not None]) for w in weighted)
    print(f"weighted plans dominated or equalled by the front: {covered_all}/{n}")
    if a.plot:
        from planner.report.front import front_plot

        w = weighted[0]
        front_plot(NAMES, fronts[0]["front"], a.plot,
                   weighted=[(f"{wt:g}:{we:g}", v) for wt, we, v, _ in w["points"]
                             if v is not None],
                   labels=("makespan (s)", "energy: battery drain (kJ)"),
                   title=f"case study: Pareto front (seed {a.seeds[0]}, population "
                         f"{a.population}) and five weighted-sum runs")
        print(f"wrote {a.plot}")


if __name__ == "__main__":
    main()
