"""Benchmark: the genetic planner beside the unified-planning engines on the IPC folders.

    python bench/bench_compare.py [--planners genetic,fast-downward,aries]
                                  [--instances 1-3] [--time-limit 60] [--out bench-out]

A thin wrapper over ``planner benchmark`` (the same sweep, CSV, summary and
plots); it resumes from ``OUT/runs.csv`` when restarted.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from planner.compare.cli import add_compare_parsers

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    parser = argparse.ArgumentParser(prog="bench_compare")
    sub = parser.add_subparsers(dest="command", required=True)
    add_compare_parsers(sub)
    argv = sys.argv[1:]
    if not argv or argv[0].startswith("-"):
        argv = ["benchmark", str(ROOT.parent / "shared" / "benchmarks"),
                "--instances", "1-3", "--out", "bench-out"] + argv
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
