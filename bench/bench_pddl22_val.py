"""VAL agreement on the PDDL 2.2 fixtures: every corruption of every plan.

    PLANNER_IPC_EXTRA=../shared/ipc-extra PYTHONPATH=$PWD .venv/bin/python bench/bench_pddl22_val.py

For each fixture plan of tests/plans/test_pddl22_against_val.py (instances
with timed initial literals and with derived predicates) and every
corruption that test knows (all of them, not the test's sample), our
verdict and VAL's; prints per plan the corruptions tried, how many VAL
rejects, and the disagreements.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from planner.compare.val import run_val  # noqa: E402
from tests.plans.test_pddl22_against_val import (FIXTURES, TIMED, DERIVED,  # noqa: E402
                                                 _load, all_corruptions)
from planner.plans import format_plan, parse_plan, read_plan, validate  # noqa: E402


def main() -> None:
    only = sys.argv[1:]  # variant-n names, e.g. psr-middle-derived-predicates-strips-2
    cases = sorted((p.stem.rsplit("-", 1)[0], int(p.stem.rsplit("-", 1)[1]))
                   for p in FIXTURES.glob("*.plan") if p.stem.rsplit("-", 1)[0] in TIMED + DERIVED
                   and (not only or p.stem in only))
    total = rejected = disagree = 0
    for variant, n in cases:
        d, p, dom, prob, task = _load(variant, n)
        plan = read_plan(FIXTURES / f"{variant}-{n}.plan")
        rows = [("valid", plan)] + list(all_corruptions(variant, plan, task).items())
        bad = []
        r = 0
        for what, x in rows:
            text = format_plan(x)
            # VAL needs up to a minute per run on psr-middle on a loaded machine
            ours, theirs = validate(task, parse_plan(text)), run_val(d, p, text, timeout=1800)
            if "did not finish" in theirs.output:
                print(f"  {what}: VAL timed out", flush=True)
            r += not theirs.valid
            if ours.valid != theirs.valid:
                bad.append(what)
        total += len(rows)
        rejected += r
        disagree += len(bad)
        print(f"{variant}-{n}: {len(rows)} plans, VAL rejects {r}, disagreements {len(bad)} {bad}",
              flush=True)
    print(f"total: {total} plans ({total - rejected} valid for VAL), {disagree} disagreements")


if __name__ == "__main__":
    main()
