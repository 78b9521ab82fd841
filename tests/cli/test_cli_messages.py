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


# --------------------------------------------------- re-plan messages
UW_PLAN = ROOT / "problems" / "underwater" / "case-study.plan"


@pytest.mark.parametrize("at, word", [("100000", "after"), ("2838.481", "at")])
def test_replan_after_the_plan_says_when_it_ended(at: str, word: str):
    proc = planner("replan", str(UW), str(UW_CASE), str(UW_PLAN), "--at", at)
    assert proc.returncode == 0, proc.stderr
    first = proc.stdout.splitlines()[0]
    assert first == (f"; {at} is {word} the end of the plan (its last step ends at 2838.481): "
                     "all 27 steps are done, and the goal holds: nothing is left to re-plan.")


def test_replan_after_the_last_start_says_what_still_runs():
    proc = planner("replan", str(UW), str(UW_CASE), str(UW_PLAN), "--at", "2084.05", "--json")
    assert proc.returncode == 0, proc.stderr
    import json
    assert json.loads(proc.stdout)["notes"] == [
        "no step of the plan starts after 2084.05: 4 running finish by 2838.481, "
        "the other 23 are done."]


def test_a_sequential_replan_past_its_last_step_says_so():
    proc = planner("replan", str(BW), str(BW_P01), str(ROOT / "problems" / "blocksworld" /
                                                    "p01.plan"), "--at", "10")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("; 10 is past the end of the plan (it has 6 steps; a "
                                  "sequential plan's T counts the steps done): all 6 steps "
                                  "are done, and the goal holds")


def test_an_abort_that_leaves_no_plan_names_what_the_aborted_steps_hold(tmp_path: Path):
    """At 50 the five vehicles are on their first moves: aborted, each keeps
    its (motion-free ?a) false, so nothing can move again; the answer says
    so, not six warnings about dead actions of the state."""
    proc = planner("replan", str(UW), str(UW_CASE), str(UW_PLAN), "--at", "50",
                   "--abort-running")
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr == "", proc.stderr      # the state's dead actions are notes
    said = proc.stdout.splitlines()[1]
    assert said.startswith(
        "; unsolvable after aborting 5 running steps at 50: an aborted step keeps what its "
        "start took and only its end gives back: (goto-below-surface auv1 base site-a) holds "
        "auv1's (motion-free auv1), (goto-below-surface auv2 base site-b) holds auv2's "
        "(motion-free auv2), "), said
    assert "; so the goal atom (data-sent anchor-e) is unreachable" in said
    assert said.endswith("or give the facts back with an event: (:event (motion-free auv1) "
                         "(motion-free auv2) (motion-free auv3) (motion-free auv4) "
                         "(motion-free auv5)).")
    verbose = planner("replan", str(UW), str(UW_CASE), str(UW_PLAN), "--at", "50",
                      "--abort-running", "--verbose")
    assert "note: durative action 'goto-below-surface' grounds to no action: its at start " \
           "(motion-free ?a) matches no fact" in verbose.stderr
    # the event the answer proposes gives the vehicles back: a valid new plan
    event = tmp_path / "back.event"
    event.write_text(said.rsplit("event: ", 1)[1].rstrip("."))
    new = tmp_path / "new.plan"
    state = tmp_path / "state.pddl"
    fixed = planner("replan", str(UW), str(UW_CASE), str(UW_PLAN), "--at", "50",
                    "--abort-running", "--event", str(event), "--generations", "5",
                    "-o", str(new), "--state-out", str(state))
    assert fixed.returncode == 0, fixed.stdout + fixed.stderr
    assert planner("validate", str(UW), str(state), str(new)).returncode == 0


# ------------------------------------------ notes on the shipped files
def test_a_solve_of_the_case_study_prints_no_notes_ground_and_verbose_do(tmp_path: Path):
    plan = tmp_path / "case.plan"
    proc = planner("solve", str(UW), str(UW_CASE), "--generations", "3", "--quiet",
                   "-o", str(plan))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "follow-pipe" not in proc.stderr and "warning" not in proc.stderr, proc.stderr
    note = (f"{UW}:311:27: note: durative action 'follow-pipe' grounds to no action: no "
            "object of the problem is of type 'pipe' (parameter ?p)")
    assert note in planner("ground", str(UW), str(UW_CASE)).stderr
    verbose = planner("validate", "--verbose", str(UW), str(UW_CASE), str(plan))
    assert verbose.returncode == 0 and note in verbose.stderr


def test_a_dead_action_the_files_did_not_mean_is_still_a_warning(tmp_path: Path):
    """An action whose precondition no reachable fact matches (a predicate
    nothing makes true) may be why a problem fails: every command prints it."""
    text = BW.read_text().replace("(holding ?x - block))",
                                  "(holding ?x - block)\n    (polished ?x - block))")
    text = text.rstrip().removesuffix(")") + (
        "\n  (:action dust :parameters (?x - block) :precondition (polished ?x)"
        " :effect (clear ?x)))\n")
    domain = tmp_path / "domain.pddl"
    domain.write_text(text)
    proc = planner("validate", str(domain), str(BW_P01),
                   str(ROOT / "problems" / "blocksworld" / "p01.plan"))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "warning: action 'dust' grounds to no action: its precondition (polished ?x) " \
           "matches no fact" in proc.stderr, proc.stderr


# ------------------------------------------------------- one clock
def test_every_time_solve_prints_counts_from_the_process_start():
    """``seconds`` was the search's own clock (0.901) while
    ``first_plan_seconds`` counted from the process start (1.024): now the
    whole run is ``seconds``, so no plan is found after the run ended."""
    import json

    proc = planner("solve", str(UW), str(UW_CASE), "--generations", "20", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    times = [r["seconds"] for r in data["improvements"]]
    assert times and data["first_plan_seconds"] == times[0]
    assert times == sorted(times) and times[-1] <= data["seconds"]
    assert data["search_seconds"] + data["polish_seconds"] <= data["seconds"]
    text = planner("solve", str(UW), str(UW_CASE), "--generations", "20", "--quiet")
    assert re.search(r"stopped: [^,]+, (\d+\.\d\d) s, seed 0", text.stdout), text.stdout
