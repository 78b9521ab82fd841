"""The command line's parser: the options a user relies on across commands."""

from __future__ import annotations

import pytest

from planner.cli import build_parser
from tests.conftest import ROOT

FILES = [str(ROOT / "domains" / "underwater.pddl"),
         str(ROOT / "problems" / "underwater" / "case-study.pddl")]
PLAN = str(ROOT / "problems" / "underwater" / "case-study.plan")
SEARCH = ["--seed", "3", "--population", "40", "--generations", "7", "--patience", "5",
          "--target-cost", "1.5", "--threads", "2", "--objective", "energy",
          "--agent-type", "auv", "--inactive-genes", "4", "--elite", "1",
          "--operators", "paper", "--w-time", "0.5", "--w-energy", "0.5", "--w-agents", "0.1",
          "--energy-fluent", "battery-level", "--epsilon", "0.02"]


def test_replan_takes_the_search_options_of_solve():
    parser = build_parser()
    solve = vars(parser.parse_args(["solve", *FILES, *SEARCH]))
    replan = vars(parser.parse_args(["replan", *FILES, PLAN, "--at", "100", *SEARCH]))
    for key in ("seed", "population", "generations", "patience", "target_cost", "threads",
                "objective", "agent_type", "inactive_genes", "elite", "operators", "w_time",
                "w_energy", "w_agents", "energy_fluent", "epsilon"):
        assert replan[key] == solve[key], key


def test_a_front_is_solve_only(capsys):
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args(["replan", *FILES, PLAN, "--at", "100",
                                   "--objective", "pareto"])
    assert exc.value.code == 2 and "invalid choice: 'pareto'" in capsys.readouterr().err
