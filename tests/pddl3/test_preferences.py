"""PDDL 3 preferences (issue 28, part A): parsed with their positions,
grounded as counters ``(is-violated p)``, validated with VAL's metric, and
searched as terms of the metric.

The files are IPC-2006's simple-preference variants and IPC-2008's
net-benefit variants (instances 1-2, ../shared/ipc-extra); the validator's
verdict and metric are compared with VAL's on the empty plan of every one,
on crafted plans whose precondition preferences fail, and on the plans the
planner writes with three corruptions each.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from textwrap import dedent

import pytest

from planner import api
from planner.cli.ground import ground_counts
from planner.errors import PDDLSemanticError, PDDLSyntaxError
from planner.ga import GAConfig
from planner.grounding.grounder import ground
from planner.pddl import model as m
from planner.pddl.parser import load, parse_problem
from planner.pddl.writer import problem_text
from planner.plans.explain import explain
from planner.plans.plan import Plan
from planner.plans.planfile import format_plan, parse_plan, read_plan
from planner.plans.validate import validate
from tests.conftest import ipc_extra
from tests.pddl3.test_constraints import _corruptions as _constraint_corruptions

SIMPLE = ["openstacks-preferences-simple", "pathways-preferences-simple",
          "rovers-metric-preferences-simple", "storage-preferences-simple",
          "tpp-preferences-simple", "trucks-preferences-simple"]
NET_BENEFIT = ["crew-planning-net-benefit-optimal-numeric-fluents",
               "elevator-net-benefit-optimal-numeric-fluents",
               "elevator-net-benefit-optimal-strips", "openstacks-net-benefit-optimal-adl",
               "openstacks-net-benefit-optimal-strips-negative-preconditions",
               "peg-solitaire-net-benefit-optimal-strips",
               "transport-net-benefit-optimal-numeric-fluents",
               "woodworking-net-benefit-optimal-numeric-fluents"]
VARIANTS = [f"ipc-2006/{v}" for v in SIMPLE] + [f"ipc-2008/{v}" for v in NET_BENEFIT]
CASES = [(v, n) for v in VARIANTS for n in (1, 2)]
TPP = "ipc-2006/tpp-preferences-simple"
COMPLEX = "ipc-2006/tpp-preferences-complex"
PLANS = Path(__file__).parent / "plans"
LOAD = ":condition (and (at start (> (ready-to-load ?g ?m) 0)) (over all (at ?t ?m)))"


def _over_all(tmp_path: Path) -> tuple[Path, Path]:
    """tpp-preferences-complex 1 (IPC 2006) with an ``over all`` preference
    in ``load``, which no IPC file has: nothing else waits at the market to
    be loaded while a load runs; the metric pays 100 per violation."""
    d, p = ipc_extra(COMPLEX, 1)
    domain = d.read_text()
    assert LOAD in domain
    out_d, out_p = tmp_path / "domain.pddl", tmp_path / "instance-1.pddl"
    out_d.write_text(domain.replace(LOAD, LOAD[:-1] + "\n (preference p-load (over all "
                                    "(forall (?g2 - goods) (<= (ready-to-load ?g2 ?m) 0)))))"))
    out_p.write_text(p.read_text().replace(
        "(:metric minimize (+", "(:metric minimize (+ (* 100 (is-violated p-load))", 1))
    return out_d, out_p


def _agree(ours, theirs) -> None:
    """The project's verdict and metric are VAL's (within 1e-6)."""
    assert ours.valid == theirs.valid, (ours.message, theirs.output)
    if theirs.valid:
        assert ours.metric == pytest.approx(theirs.value, abs=1e-6), theirs.output


# ------------------------------------------------------------------ parsing
def test_goal_and_precondition_preferences_are_lifted_out_of_their_formulas():
    d, p = ipc_extra(TPP, 1)
    domain, problem = load(d, p)
    drive = next(a for a in domain.actions if a.name == "drive")
    (pref,) = drive.preferences
    assert pref.name == "p-drive" and pref.when is None
    assert isinstance(pref.body, m.Forall)             # the GD, as written
    assert len(drive.precondition.parts) == 2          # the hard part only
    names = [x.name for x in problem.preferences]
    assert names == ["p0a", "p1a", "p2a", "p3a", "p4a"]
    assert [v.name for v in problem.preferences[0].variables] == ["?g"]
    assert problem.goal == m.And(())                   # no hard goal is left
    assert (pref.span.line, pref.span.column) == (23, 21)


def test_durative_condition_preferences_in_both_forms_and_anonymous_ones(tmp_path):
    d = tmp_path / "d.pddl"
    d.write_text(dedent("""\
        (define (domain dp)
          (:requirements :durative-actions :preferences)
          (:predicates (p) (r) (done))
          (:durative-action a
            :parameters ()
            :duration (= ?duration 2)
            :condition (and (at start (p)) (preference ps (at start (p)))
                            (at end (preference pe (r))) (preference (at end (done))))
            :effect (at end (done))))
        """))
    p = tmp_path / "p.pddl"
    p.write_text("(define (problem q) (:domain dp) (:init (p))\n"
                 "  (:goal (and (done) (preference (p))))\n"
                 "  (:metric minimize (+ (is-violated ps) (is-violated pe))))\n")
    domain, problem = load(d, p)
    (a,) = domain.actions
    assert [(x.name, x.when) for x in a.preferences] == [("ps", "start"), ("pe", "end"),
                                                         (None, "end")]
    assert [c.when for c in a.conditions] == ["start"]
    assert [x.name for x in problem.preferences] == [None]
    assert problem.metric.expr.lhs == m.IsViolated("ps")


def test_written_problem_reads_back_the_same():
    d, p = ipc_extra(TPP, 1)
    domain, problem = load(d, p)
    again = parse_problem(problem_text(problem), domain=domain)
    assert again == problem


def _problem(tmp_path, goal: str, metric: str = "(is-violated p0)"):
    d, _ = ipc_extra(TPP, 1)
    p = tmp_path / "p.pddl"
    p.write_text(dedent(f"""\
        (define (problem p) (:domain TPP-PropositionalSimplePreferences)
        (:objects market1 - market depot1 - depot truck1 - truck goods1 - goods)
        (:init (at truck1 depot1) (connected depot1 market1))
        (:goal {goal})
        (:metric minimize {metric}))
        """))
    return d, p


def test_a_preference_under_or_is_refused_at_its_position(tmp_path):
    d, p = _problem(tmp_path, "(and (preference p0 (at truck1 market1)) "
                              "(or (at truck1 depot1) (preference p1 (at truck1 depot1))))")
    with pytest.raises(PDDLSyntaxError, match="a preference under 'or' in a goal") as info:
        load(d, p)
    assert (info.value.span.line, info.value.span.column) == (4, 72)


def test_a_preference_inside_a_preference_is_refused(tmp_path):
    d, p = _problem(tmp_path, "(preference p0 (and (at truck1 market1) "
                              "(preference p1 (at truck1 depot1))))")
    with pytest.raises(PDDLSyntaxError, match="inside another preference") as info:
        load(d, p)
    assert (info.value.span.line, info.value.span.column) == (4, 48)


def test_an_undefined_preference_in_the_metric_is_refused_with_a_suggestion(tmp_path):
    d, p = _problem(tmp_path, "(preference p0 (at truck1 market1))",
                    "(+ (is-violated p0) (* 2 (is-violated p-drvie)))")
    with pytest.raises(PDDLSemanticError, match="undefined preference 'p-drvie'") as info:
        load(d, p)
    err = info.value
    assert (err.span.line, err.span.column) == (5, 57)
    assert err.hint == "did you mean 'p-drive'?"
    # the command line: the position and exit status 2, no traceback
    out = subprocess.run([sys.executable, "-m", "planner", "ground", str(d), str(p)],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert f"{p}:5:57: undefined preference 'p-drvie' (metric)" in out.stderr
    assert "Traceback" not in out.stderr


def test_is_violated_takes_one_name(tmp_path):
    d, p = _problem(tmp_path, "(preference p0 (at truck1 market1))", "(is-violated p0 p1)")
    with pytest.raises(PDDLSyntaxError, match="'is-violated' takes one preference name") as info:
        load(d, p)
    assert info.value.span.line == 5


def test_an_over_all_preference_is_grounded_per_action_and_binding(tmp_path):
    d, p = _over_all(tmp_path)
    task = ground(*load(d, p))
    during = task.preferences.during
    loads = {a.label for a in task.actions if a.name == "load"}
    assert {g.action for g in during} == loads and len(during) == len(loads)
    assert all(g.name == "p-load" and g.when == "all" for g in during)
    # not an effect: the load actions count nothing themselves
    assert not any(a.start_effect.conditional or a.end_effect.conditional
                   for a in task.actions if a.name == "load")
    assert ground_counts(task)["precondition_preferences"] == 2    # p-drive, p-load


# --------------------------------------------------------------- grounding
def test_each_forall_binding_is_a_ground_instance_with_its_name():
    d, p = ipc_extra(TPP, 1)
    task = ground(*load(d, p))
    prefs = task.preferences
    assert prefs.names == ("p-drive", "p0a", "p1a", "p2a", "p3a", "p4a")
    by_name: dict[str, list] = {}
    for g in prefs.goal:
        by_name.setdefault(g.name, []).append(g.binding)
    assert by_name["p0a"] == [("goods1",), ("goods2",), ("goods3",)]
    # goal preferences are not hard goals, the precondition one restricts nothing
    assert len(task.goal) == 1 and task.goal[0].is_empty()
    drives = [a for a in task.actions if a.name == "drive"]
    assert all(len(a.start.pos) == 1 for a in drives)  # (at ?t ?from) only
    assert all(a.start_effect.conditional for a in drives)
    assert all(task.fluents[i] == ("is-violated", (n,)) for n, i in
               zip(prefs.names, prefs.counter.tolist()))


@pytest.mark.parametrize("variant,n", CASES, ids=[f"{v.split('/')[1]}-{n}" for v, n in CASES])
def test_the_empty_plan_has_vals_verdict_and_metric(variant, n, val):
    d, p = ipc_extra(variant, n)
    task = ground(*load(d, p))
    ours = validate(task, Plan(()))
    _agree(ours, val(d, p, ""))


# -------------------------------------------------------------- validation
TPP_PLAN = """\
(drive truck1 depot1 market1)
(buy truck1 goods1 market1 level0 level1 level0 level1)
(drive truck1 market1 depot1)
(drive truck1 depot1 market1)
(drive truck1 market1 depot1)
(drive truck1 depot1 market1)
(load goods1 truck1 market1 level0 level1 level0 level1)
(drive truck1 market1 depot1)
(unload goods1 truck1 depot1 level0 level1 level0 level1)
"""


def test_a_precondition_preference_counts_each_step_applied_with_it_false(tmp_path, val):
    d, p = ipc_extra(TPP, 1)
    plan_file = tmp_path / "tpp.plan"
    plan_file.write_text(TPP_PLAN)
    task = ground(*load(d, p))
    result = validate(task, read_plan(plan_file))
    # steps 3 and 5 leave the market with goods1 bought and not loaded
    assert dict(result.violated) == {"p-drive": 2, "p0a": 2, "p1a": 3, "p2a": 3}
    assert result.metric == 22
    _agree(result, val(d, p, TPP_PLAN))
    text = explain(task, read_plan(plan_file), result)
    assert "preference p-drive VIOLATED at step 3, step 5" in text
    assert "preference p0a (stored goods2 level1) VIOLATED at the end" in text
    assert "count    violated: p-drive x2, p0a x2, p1a x3, p2a x3" in text


DURATIVE = """\
(define (domain dp)
  (:requirements :typing :durative-actions :preferences)
  (:predicates (p) (pp) (q) (r) (done))
  (:durative-action a
    :parameters ()
    :duration (= ?duration 2)
    :condition (and (preference ps (at start (p))) (preference pe (at end (r))))
    :effect (and (at end (done)) (at start (not (p)))))
  (:durative-action flip
    :parameters ()
    :duration (= ?duration 1)
    :condition (at start (pp))
    :effect (and (at start (q)) (at end (not (q))) (at end (r)))))
"""


@pytest.mark.parametrize("plan,metric", [
    ("0.000: (a) [2.000]\n0.000: (flip) [1.000]\n", 0),
    ("0.000: (a) [2.000]\n", 100),
    ("0.000: (a) [2.000]\n1.500: (flip) [1.000]\n", 100),
    ("0.000: (a) [2.000]\n0.000: (flip) [1.000]\n3.000: (a) [2.000]\n", 1),
])
def test_durative_start_and_end_preferences_count_as_val_counts(tmp_path, val, plan, metric):
    d, p = tmp_path / "d.pddl", tmp_path / "p.pddl"
    d.write_text(DURATIVE)
    p.write_text("(define (problem dp1) (:domain dp) (:init (p) (pp)) (:goal (and (done)))\n"
                 "  (:metric minimize (+ (* 1 (is-violated ps)) (* 100 (is-violated pe)))))\n")
    (tmp_path / "plan").write_text(plan)
    result = validate(ground(*load(d, p)), read_plan(tmp_path / "plan"))
    assert result.metric == metric
    _agree(result, val(d, p, plan))


#: tpp-preferences-complex 1's plan (seed 0, tests/pddl3/plans), and two
#: with more happenings inside (load goods3 ...), which runs 2316.02-2331.02
OVER_ALL_PLAN = (PLANS / "tpp-preferences-complex-1.plan").read_text()
LOAD_GOODS2 = "2316.030: (load goods2 truck1 market1) [5.000]\n"
LATE_LOAD = OVER_ALL_PLAN.replace(LOAD_GOODS2, "2320.000: (load goods2 truck1 market1) [5.000]\n")
BUY_INSIDE = "".join(
    line.replace("6978.030:", "2321.000:") for line in LATE_LOAD.splitlines(keepends=True))


@pytest.mark.parametrize("plan,count", [(OVER_ALL_PLAN, 1), (LATE_LOAD, 3), (BUY_INSIDE, 8)],
                         ids=["written", "late-load", "buy-inside"])
def test_an_over_all_preference_counts_as_val_counts(tmp_path, val, plan, count):
    """VAL counts a violation per happening from the step's start to the last
    one before its end whose state breaks it: the written plan's load of
    goods3 starts with goods2 bought, not loaded (1); loading goods2 at 2320
    leaves three happenings (its start, the two buys' ends) in which goods2
    waits (3); buying goods1 at 2321 adds its start and end and load goods2's
    end to load goods3's count, and two to load goods2's (8)."""
    d, p = _over_all(tmp_path)
    task = ground(*load(d, p))
    result = validate(task, parse_plan(plan))
    assert result.valid, result.message
    assert dict(result.violated)["p-load"] == count
    _agree(result, val(d, p, plan))
    if plan is BUY_INSIDE:
        text = explain(task, parse_plan(plan), result)
        assert "over all VIOLATED at step 3, (load goods3 truck1 market1): p-load x6" in text
        assert "over all VIOLATED at step 5, (load goods2 truck1 market1): p-load x2" in text


# ------------------------------------------------------------------ search
def _corruptions(text: str) -> list[str]:
    """Three corruptions of a sequential plan: its last step dropped, its
    first two steps swapped, its first step repeated at the end."""
    steps = [line for line in text.splitlines() if line.strip().startswith("(")]
    out = [steps[:-1], steps[1:2] + steps[:1] + steps[2:], steps + steps[:1]]
    return ["\n".join(s) + "\n" for s in out]


#: (variant, instance, generations): seeded runs whose plan beats the empty plan
SOLVED = [(TPP, 1, 1000), ("ipc-2006/pathways-preferences-simple", 1, 1000),
          ("ipc-2008/crew-planning-net-benefit-optimal-numeric-fluents", 1, 300),
          ("ipc-2008/peg-solitaire-net-benefit-optimal-strips", 1, 300)]


@pytest.mark.parametrize("variant,n,generations", SOLVED,
                         ids=[v.split("/")[1] for v, _, _ in SOLVED])
def test_the_plans_written_beat_the_empty_plan_and_val_agrees(variant, n, generations, val):
    d, p = ipc_extra(variant, n)
    loaded = api.load(d, p)
    outcome = api.solve(loaded, GAConfig(population=100, generations=generations), seed=1)
    assert outcome.solved, outcome.validation.message
    text = format_plan(outcome.plan)
    theirs = val(d, p, text)
    _agree(outcome.validation, theirs)
    empty = val(d, p, "")
    sense = loaded.task.metric.sense
    gain = (empty.value - theirs.value) if sense == "minimize" else (theirs.value - empty.value)
    assert gain > 0, (theirs.value, empty.value)
    for bad in _corruptions(text):
        _agree(validate(loaded.task, parse_plan(bad)), val(d, p, bad))


def test_the_fitness_prices_the_goal_preferences_as_the_metric_does(tmp_path):
    from planner.ga.sim.fitness import prepare

    d, p = ipc_extra(TPP, 1)
    task = ground(*load(d, p))
    result = validate(task, parse_plan(TPP_PLAN))
    model = prepare(task, GAConfig())
    final = result.final_state.facts[None, :]
    # 22 in all, of which p-drive's 2 violations are counted by the steps
    assert model.soft.cost(final).tolist() == [20.0]
    assert model.soft.cost(task.init[None, :]).tolist() == [21.0]   # the empty plan


def test_the_search_prices_each_over_all_violation_as_the_metric_does(tmp_path):
    """The post-pass of the fitness (planner.ga.constrained) counts the
    over-all preference on a row's trajectory: the late load's two more
    violations cost twice what the metric pays for one."""
    from planner.ga.constrained import broken_counts, judged
    from planner.ga.sim.fitness import TimedSteps, prepare

    d, p = _over_all(tmp_path)
    task = ground(*load(d, p))
    assert judged(task)
    price = prepare(task, GAConfig()).compiled.energy_coef

    def cost(text: str) -> float:
        steps = parse_plan(text).steps
        actions = tuple(task.action_index()[(s.name, s.args)][0] for s in steps)
        timed = TimedSteps(actions, (0,) * len(steps), tuple(s.start for s in steps),
                           tuple(s.duration for s in steps))
        return broken_counts(task, timed, price)[1]

    one = price[task.preferences.counter_of("p-load")]
    assert one > 0
    assert cost(LATE_LOAD) - cost(OVER_ALL_PLAN) == pytest.approx(2 * one)


def test_a_plan_searched_with_an_over_all_preference_keeps_it_and_val_agrees(tmp_path, val):
    d, p = _over_all(tmp_path)
    loaded = api.load(d, p)
    outcome = api.solve(loaded, GAConfig(population=100, generations=50), seed=1)
    assert outcome.solved, outcome.validation.message
    assert "p-load" not in dict(outcome.validation.violated)
    text = format_plan(outcome.plan)
    _agree(outcome.validation, val(d, p, text))
    for bad in _constraint_corruptions(outcome.plan):
        bad_text = format_plan(bad)
        _agree(validate(loaded.task, parse_plan(bad_text)), val(d, p, bad_text))


def test_validate_and_ground_print_the_preferences(tmp_path):
    d, p = ipc_extra(TPP, 1)
    plan = tmp_path / "tpp.plan"
    plan.write_text(TPP_PLAN)
    run = [sys.executable, "-m", "planner"]
    out = subprocess.run(run + ["validate", str(d), str(p), str(plan)], capture_output=True,
                         text=True)
    assert out.returncode == 0
    assert out.stdout.splitlines() == ["VALID: makespan 9, metric 22",
                                       "violated preferences: p-drive x2, p0a x2, p1a x3, p2a x3"]
    out = subprocess.run(run + ["ground", str(d), str(p)], capture_output=True, text=True)
    assert ("  prefs    6 preferences: 16 goal preference instances, 1 counted in action "
            "preconditions") in out.stdout.splitlines()


def test_unified_planning_gets_no_problem_without_its_preferences():
    from planner.compare.upmodel import NotExpressible, build

    d, p = ipc_extra(TPP, 1)
    with pytest.raises(NotExpressible, match="preferences"):
        build(*load(d, p))
