"""The compare and benchmark subcommands, on a parser of their own."""

from __future__ import annotations

import argparse

from planner.compare.cli import add_compare_parsers
from tests.conftest import ROOT, instance


def _parse(argv):
    parser = argparse.ArgumentParser(prog="planner")
    add_compare_parsers(parser.add_subparsers(dest="command", required=True))
    return parser.parse_args(argv)


def test_compare_prints_markdown_and_writes_csv(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    d, p = instance("blocks", 1)
    csv_path = tmp_path / "rows.csv"
    args = _parse(["compare", str(d), str(p), "--planners", "tests.compare.fakes:wrong_plan",
                   "--time-limit", "5", "--markdown", "--csv", str(csv_path)])
    assert args.func(args) == 0  # the genetic planner was not asked
    out = capsys.readouterr().out
    assert out.startswith("| planner | status | reader | valid (ours) | valid (VAL) |")
    assert "| tests.compare.fakes:wrong_plan | solved | - | NO |" in out
    assert csv_path.read_text().startswith("planner,status,valid,val_valid,seconds")


def test_a_population_too_large_for_memory_is_refused_before_any_run(capsys):
    from planner.cli import main

    d, p = instance("blocks", 1)
    assert main(["compare", str(d), str(p), "--planners", "genetic",
                 "--population", "1000000000"]) == 2
    captured = capsys.readouterr()
    assert "population 1000000000 needs at least" in captured.err
    assert "of memory" in captured.err and captured.out == ""


def test_a_child_run_refuses_a_population_too_large_for_memory(monkeypatch):
    from planner.compare import runners
    from planner.ga.search import memory

    monkeypatch.setattr(memory, "available_bytes", lambda: 2**20)
    d, p = instance("blocks", 1)
    report = runners._run_genetic(str(d), str(p), 5.0, 0, {"population": 100_000})
    assert report["status"] == "error"
    assert "population 100000 needs at least" in report["reason"]


def test_benchmark_options():
    args = _parse(["benchmark", "somewhere", "--planners", "genetic,aries", "--instances", "1-3",
                   "--time-limit", "7", "--out", "res"])
    assert (args.dir, args.planners, args.instances, args.time_limit, args.out) == \
        ("somewhere", "genetic,aries", "1-3", 7.0, "res")
    from planner.compare.cli import _seeds

    assert _seeds(args) == [0]                                  # --seed's default
    assert _seeds(_parse(["benchmark", "d", "--seed", "4"])) == [4]
    assert _seeds(_parse(["benchmark", "d", "--seeds", "1-3,7"])) == [1, 2, 3, 7]
    args = _parse(["benchmark", "d", "--seeds", "1-2", "--best-known", "best.csv"])
    assert (args.seeds, args.best_known) == ("1-2", "best.csv")
