"""The command line on PDDL 2.2 files: what works, and what the search refuses."""

from __future__ import annotations

import pytest

from tests.cli.shell import assert_bad_input, planner
from tests.conftest import ROOT, ipc_extra

FIX = ROOT / "tests" / "fixtures"


def test_solve_refuses_timed_literals_with_their_position():
    d, p = ipc_extra("ipc-2004/satellite-complex-time-windows-strips")
    proc = planner("solve", str(d), str(p), "--seed", "1")
    assert_bad_input(proc, f"{p}:89:9: the genetic search does not support timed initial "
                           "literals yet", "(at 143.00 (active window0 satellite0))")
    assert proc.stdout == ""


def test_solve_refuses_derived_predicates_with_their_position(tmp_path):
    out = tmp_path / "plan.txt"
    proc = planner("solve", str(FIX / "pddl22" / "lights-domain.pddl"),
                   str(FIX / "pddl22" / "lights-p01.pddl"), "-o", str(out))
    assert_bad_input(proc, "lights-domain.pddl:6:2: the genetic search does not support "
                           "derived predicates yet")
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
