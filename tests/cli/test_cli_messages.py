"""Messages that used to mislead a new user (issue 21), on the project's own
files and the real command line: each says what is wrong, where, and what
to do, instead of a true but unhelpful fact."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from planner.errors import PlannerError
from planner.pddl.parser import parse_domain_file, parse_problem_file
from tests.cli.shell import assert_bad_input, planner
from tests.conftest import ROOT

BW = ROOT / "domains" / "blocksworld.pddl"
BW_P01 = ROOT / "problems" / "blocksworld" / "p01.pddl"
UW = ROOT / "domains" / "underwater.pddl"
UW_CASE = ROOT / "problems" / "underwater" / "case-study.pddl"


def _misspell(src: Path, keyword: str, typo: str, dest: Path) -> tuple[int, int]:
    """``src`` with the first ``keyword`` outside a comment written ``typo``,
    saved as ``dest``; the typo's line and column (1-based)."""
    lines = src.read_text().splitlines(keepends=True)
    for n, line in enumerate(lines):
        code = line.split(";", 1)[0]
        m = re.search(re.escape(keyword) + r"(?![\w-])", code)
        if m:
            lines[n] = line[:m.start()] + typo + line[m.end():]
            dest.write_text("".join(lines))
            return n + 1, m.start() + 1
    raise AssertionError(f"{keyword} not in {src}")


# ------------------------------------------------- misspelt keywords
def test_a_misspelt_precondition_names_the_keyword_at_its_position(tmp_path: Path):
    domain = tmp_path / "domain.pddl"
    line, col = _misspell(BW, ":precondition", ":precondtion", domain)
    proc = planner("solve", str(domain), str(BW_P01))
    assert_bad_input(proc, f"{domain}:{line}:{col}: unexpected ':precondtion'",
                     "hint: did you mean ':precondition'?")
    assert "missing its ')'" not in proc.stderr


@pytest.mark.parametrize("src, keyword, typo", [
    (BW, ":effect", ":efect"),
    (BW, ":parameters", ":paramters"),
    (BW, ":requirements", ":requirments"),
    (BW, ":requirements", "requirements"),      # the colon forgotten
    (BW, ":predicates", ":predicats"),
    (BW, ":types", ":type"),
    (BW, ":action", ":acton"),
    (UW, ":functions", ":functons"),
    (UW, ":durative-action", ":durativ-action"),
    (UW, ":duration", ":duraton"),
    (UW, ":condition", ":conditon"),
])
def test_every_misspelt_domain_keyword_gets_its_correction(src: Path, keyword: str, typo: str,
                                                           tmp_path: Path):
    domain = tmp_path / "domain.pddl"
    line, col = _misspell(src, keyword, typo, domain)
    with pytest.raises(PlannerError) as err:
        parse_domain_file(domain)
    assert (err.value.span.line, err.value.span.column) == (line, col)
    assert err.value.hint == f"did you mean '{keyword}'?"


@pytest.mark.parametrize("keyword, typo", [
    (":domain", ":domian"), (":objects", ":objets"), (":init", ":inti"),
    (":goal", ":gaol"), (":metric", ":metirc"),
])
def test_every_misspelt_problem_keyword_gets_its_correction(keyword: str, typo: str,
                                                            tmp_path: Path):
    problem = tmp_path / "problem.pddl"
    line, col = _misspell(UW_CASE, keyword, typo, problem)
    with pytest.raises(PlannerError) as err:
        parse_problem_file(problem, domain=parse_domain_file(UW))
    assert (err.value.span.line, err.value.span.column) == (line, col)
    assert err.value.hint == f"did you mean '{keyword}'?"


@pytest.mark.parametrize("requirement, typo", [
    (":strips", ":stirps"), (":typing", ":typng"), (":durative-actions", ":durative-action"),
    (":numeric-fluents", ":numeric-fluent"),
])
def test_a_misspelt_requirement_gets_its_correction(requirement: str, typo: str,
                                                    tmp_path: Path):
    src = BW if requirement in (":strips", ":typing") else UW
    domain = tmp_path / "domain.pddl"
    line, col = _misspell(src, requirement, typo, domain)
    with pytest.raises(PlannerError) as err:
        parse_domain_file(domain)
    assert (err.value.span.line, err.value.span.column) == (line, col)
    assert err.value.hint == f"did you mean '{requirement}'?"


def test_a_missing_paren_before_a_right_keyword_keeps_its_hint(tmp_path: Path):
    """``(:predicates ...`` without its ')' before ``(:action``: no keyword is
    misspelt, so the hint is still the missing ')'."""
    text = BW.read_text().replace("(holding ?x - block))", "(holding ?x - block)")
    domain = tmp_path / "domain.pddl"
    domain.write_text(text)
    with pytest.raises(PlannerError) as err:
        parse_domain_file(domain)
    assert err.value.hint == "a section such as (:requirements ...) may be missing its ')'"


# ------------------------------------------------------ an empty plan
@pytest.mark.parametrize("command", ["validate", "explain"])
@pytest.mark.parametrize("text", ["", "; a plan file with comments only\n\n"])
def test_an_empty_plan_file_says_the_plan_has_no_steps(command: str, text: str, tmp_path: Path):
    plan = tmp_path / "empty.plan"
    plan.write_text(text)
    proc = planner(command, str(BW), str(BW_P01), str(plan))
    assert proc.returncode == 1, proc.stderr
    assert (f"The plan has no steps ({plan} holds no step line), and the goal does not hold "
            "in the initial state: the facts (on a b), (on b c) are false.") in proc.stdout


def test_an_empty_plan_with_timed_literals_says_when_the_goal_is_checked(tmp_path: Path):
    plan = tmp_path / "empty.plan"
    plan.write_text("")
    proc = planner("validate", str(ROOT / "domains" / "underwater-windows.pddl"),
                   str(ROOT / "problems" / "underwater" / "case-study-windows.pddl"), str(plan))
    assert proc.returncode == 1, proc.stderr
    assert proc.stdout.startswith(f"INVALID: The plan has no steps ({plan} holds no step line), "
                                  "and the goal does not hold after the last timed literal "
                                  "(time 2634.000): the facts (data-sent ")
