"""planner monitor on the case study's event script (issue 26): per event,
whether the plan held, the re-plan's first valid plan and its wall time,
the plan checked by VAL against the state written for it.

    python bench/bench_monitor.py [--seeds 0-4] [--budget 2]
                                  [--events problems/underwater/events/mission.pddl]

Each seed runs the whole script in this process (``api.Monitor``, the
search anytime within ``--budget`` wall seconds per event); prints one
line per event and seed, then the median and the worst first-plan time of
the re-plans and how many missions completed.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner import api  # noqa: E402
from planner.api.monitor import Monitor  # noqa: E402
from planner.compare.val import run_val  # noqa: E402
from planner.pddl.event import read_events  # noqa: E402
from planner.plans.planfile import format_plan, read_plan  # noqa: E402

UW = ROOT / "problems" / "underwater"


def _seeds(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--budget", type=float, default=2.0)
    ap.add_argument("--events", default=str(UW / "events" / "mission.pddl"))
    ap.add_argument("--domain", default=str(ROOT / "domains" / "underwater.pddl"))
    ap.add_argument("--problem", default=str(UW / "case-study.pddl"))
    ap.add_argument("--plan", default=str(UW / "case-study.plan"))
    args = ap.parse_args()
    loaded = api.load(args.domain, args.problem)
    plan, events = read_plan(args.plan), read_events(args.events)
    firsts, walls, completed, invalid = [], [], 0, 0
    for seed in _seeds(args.seeds):
        m = Monitor(loaded, plan, budget=args.budget, seed=seed)
        for e in events:
            w0 = time.monotonic()
            c = m.event(e.at, e)
            wall = time.monotonic() - w0
            ok = None
            if c.plan is not None:
                with tempfile.NamedTemporaryFile("w", suffix=".pddl") as st:
                    st.write(c.state_text)
                    st.flush()
                    ok = run_val(args.domain, st.name, format_plan(c.plan)).valid
                invalid += not ok
            if c.replanned:
                walls.append(wall)
                if c.first_plan_seconds is not None:
                    firsts.append(c.first_plan_seconds)
            print(f"seed {seed} event at {e.at:g}: holds={c.holds} replanned={c.replanned} "
                  f"first_plan={c.first_plan_seconds and round(c.first_plan_seconds, 2)} "
                  f"wall={wall:.2f} VAL={ok}")
            if m.stopped:
                break
        completed += m.finish().completed
    if firsts:
        print(f"re-plans: {len(walls)}, first plan median {statistics.median(firsts):.2f} s, "
              f"worst {max(firsts):.2f} s; wall median {statistics.median(walls):.2f} s, "
              f"worst {max(walls):.2f} s")
    print(f"missions completed: {completed} of {len(_seeds(args.seeds))}; plans VAL refused: "
          f"{invalid}")


if __name__ == "__main__":
    main()
