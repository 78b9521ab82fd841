"""The command line on PDDL 2.2 files: what works, and what the search refuses."""

from __future__ import annotations

import pytest

from tests.cli.shell import assert_bad_input, planner
from tests.conftest import ROOT, ipc_extra

FIX = ROOT / "tests" / "fixtures"


def test_solve_refuses_timed_literals_without_durative_actions(tmp_path):
    out = tmp_path / "plan.txt"
    proc = planner("solve", str(FIX / "pddl22" / "seq-domain.pddl"),
                   str(FIX / "pddl22" / "seq-p01.pddl"), "-o", str(out))
    assert_bad_input(proc, "seq-p01.pddl:2:10: the genetic search supports timed initial "
                           "literals only with durative actions")
    assert not out.exists()


@pytest.mark.parametrize("variant", ["airport-temporal-time-windows-strips",
                                     "psr-middle-derived-predicates-strips"])
def test_validate_explain_and_gantt_work_on_the_ipc_files(variant, tmp_path):
    d, p = ipc_extra(f"ipc-2004/{variant}")
    plan = FIX / "plans" / f"{variant}-1.plan"
    proc = planner("validate", str(d), str(p), str(plan))
    assert proc.returncode == 0 and proc.stdout.startswith("VALID"), proc.stderr
    proc = planner("explain", str(d), str(p), str(plan))
    assert proc.returncode == 0, proc.stderr
    if "airport" in variant:
        assert "timed literal: (at 34 (blocked seg_rwtw2_0_10 dummy_landing_airplane))" \
            in proc.stdout
        png = tmp_path / "chart.png"
        proc = planner("gantt", str(d), str(p), str(plan), "-o", str(png))
        assert proc.returncode == 0 and png.stat().st_size > 1000, proc.stderr


def test_ground_counts_timed_literals_and_derived_rules():
    proc = planner("ground", str(FIX / "pddl22" / "lights-domain.pddl"),
                   str(FIX / "pddl22" / "lights-p01.pddl"))
    assert proc.returncode == 0, proc.stderr
    assert "  derived  8 rules for 8 derived facts, 2 strata\n" in proc.stdout
    proc = planner("ground", str(FIX / "pddl22" / "window-domain.pddl"),
                   str(FIX / "pddl22" / "window-p01.pddl"), "--json")
    assert '"timed_literals": 2' in proc.stdout and "derived" not in proc.stdout
