"""Which reading of the files each unified-planning engine gets, on instance 1
of every variant of ../shared/ipc-extra and ../shared/benchmarks.

Run: ``python bench/sweep_readers.py [--timeout S]``.  For each variant that
the project reads (``planner.api.load``: parsed and grounded, as ``planner
ground``), the engine run's reader (:func:`planner.compare.runners._read_for_engine`:
UP's ``PDDLReader``, else the UP problem built from the project's model) and,
for each engine installed, whether it supports the problem's kind or which
features it lacks.  One JSON line per variant, then a summary: how many
variants each reader served, and how many were refused for the reader alone
(the target of issue 25: none).  In one process, each variant under a
SIGALRM limit; exit status 0 always: a survey, not a test.

``--solve S``: also run every engine that supports a variant read through
the project's reading (``run_planner``, S seconds each) and check its plan
with both validators on the original files (``Judge``): a ``solve`` field
per engine, and a count in the summary.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import warnings
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
SHARED = ROOT.parent / "shared"


class _Alarm(Exception):
    pass


def _alarm(*_: object) -> None:
    raise _Alarm("over the time limit")


def variants() -> list[tuple[str, Path, Path]]:
    """(label, domain, instance 1) of every variant folder under ../shared."""
    out = []
    for root in (SHARED / "ipc-extra", SHARED / "benchmarks"):
        for inst_dir in sorted(root.rglob("instances")):
            folder = inst_dir.parent
            problem = inst_dir / "instance-1.pddl"
            domain = folder / "domain.pddl"
            if not domain.is_file():
                domain = folder / "domains" / "domain-1.pddl"
            if problem.is_file() and domain.is_file():
                out.append((str(folder.relative_to(SHARED)), domain, problem))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timeout", type=int, default=120, help="seconds per variant")
    ap.add_argument("--solve", type=float, metavar="S",
                    help="run the engines on the project's readings, S seconds each")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    import unified_planning as up

    from planner import api
    from planner.compare.engine import unsupported_features
    from planner.compare.runners import ENGINES, _read_for_engine, missing_requirement
    from planner.errors import UnsupportedRequirementError

    env = up.environment.get_environment()
    env.credits_stream = None
    signal.signal(signal.SIGALRM, _alarm)
    from planner.compare.rows import Judge
    from planner.compare.runners import run_planner

    readers: Counter[str] = Counter()
    solved: Counter[str] = Counter()
    not_ours = 0
    for label, domain, problem in variants():
        rec: dict[str, object] = {"variant": label}
        signal.alarm(args.timeout)
        try:
            try:
                api.load(domain, problem)
            except Exception as exc:  # noqa: BLE001 - a survey row, not a crash
                not_ours += 1
                rec["ours"] = f"{type(exc).__name__}: {str(exc).splitlines()[0]}"[:200]
                print(json.dumps(rec), flush=True)
                continue
            try:
                up_problem, built, _ = _read_for_engine(env, str(domain), str(problem))
            except UnsupportedRequirementError as err:
                rec["reader"] = "refused"
                rec["reason"] = str(err)[:300]
                readers["derived" if "derived predicates" in str(err) else "refused"] += 1
                print(json.dumps(rec), flush=True)
                continue
            rec["reader"] = "up" if built is None else "planner"
            readers[str(rec["reader"])] += 1
            engines = {}
            for name, (engine, _) in ENGINES.items():
                if missing_requirement(name) is not None:
                    engines[name] = "not installed"
                    continue
                cls = env.factory.engine(engine)
                engines[name] = "ok" if cls.supports(up_problem.kind) else ", ".join(
                    unsupported_features(up_problem.kind, cls.supported_kind())).lower()
            rec["engines"] = engines
            if args.solve and built is not None:
                signal.alarm(0)   # each run has its own limit
                judge = Judge(domain, problem)
                rec["solve"] = {}
                for name in (n for n, ok in engines.items() if ok == "ok"):
                    row = judge.row(run_planner(name, domain, problem, time_limit=args.solve))
                    accepted = row.status == "solved" and row.valid and row.val_valid
                    what = "solved, both validators accept" if accepted else row.status
                    solved[what] += 1
                    rec["solve"][name] = what + (f": {row.note[:120]}" if row.note else "")
        except _Alarm as exc:
            rec["reader"] = f"timeout: {exc}"
            readers["timeout"] += 1
        finally:
            signal.alarm(0)
        print(json.dumps(rec), flush=True)
    read = sum(readers.values())
    print(f"# {read} variants read by the project ({not_ours} not): unified-planning's "
          f"reader {readers['up']}, the project's reading {readers['planner']}, refused "
          f"for derived predicates (unified-planning has none) {readers['derived']}, refused "
          f"for the reader alone {readers['refused']}, timeouts {readers['timeout']}")
    if solved:
        print(f"# engine runs on the project's readings ({args.solve:g} s each): "
              + ", ".join(f"{what} {n}" for what, n in solved.most_common()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
