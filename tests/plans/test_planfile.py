"""Plan files: the IPC formats, errors with positions, atomic writes, round trips."""

from __future__ import annotations

import os
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.errors import InputFileError, PlanSyntaxError
from planner.plans import Plan, PlanStep, format_plan, parse_plan, read_plan, write_plan


def test_sequential_plan_with_comments_blank_lines_and_any_case():
    p = parse_plan("; a plan\n\n(Pick-Up A)   ; first\n  (STACK a B)\n; cost = 2\n")
    assert not p.temporal
    assert [(s.name, s.args) for s in p.steps] == [("pick-up", ("a",)), ("stack", ("a", "b"))]
    assert all(s.start is None and s.duration is None for s in p.steps)


def test_numbered_sequential_plan_is_ordered_by_its_numbers():
    p = parse_plan("1: (stack a b)\n0: (pick-up a)\n")
    assert not p.temporal
    assert [s.name for s in p.steps] == ["pick-up", "stack"]
    assert p == parse_plan("(pick-up a)\n(stack a b)")


def test_equal_or_fractional_numbers_make_timed_instantaneous_steps():
    # VAL executes equal times as one happening, so they must not become an order
    p = parse_plan("0: (pick-up a)\n0: (pick-up b)\n")
    assert p.temporal and [s.start for s in p.steps] == [0.0, 0.0]
    assert all(s.duration is None for s in p.steps)
    assert parse_plan("0.5: (a)\n1.5: (b)").temporal


def test_temporal_plan():
    p = parse_plan("0.000: (turn_to s d1 d2) [18.170]\n18.180: (switch_on i s) [2.000]\n"
                   "20.5: (noop)\n")
    assert p.temporal
    assert p.steps[0] == PlanStep("turn_to", ("s", "d1", "d2"), start=0.0, duration=18.17)
    assert p.steps[1].start == 18.18 and p.steps[1].duration == 2.0
    assert p.steps[2].duration is None  # an instantaneous step inside a temporal plan


def test_step_spans_point_at_the_step():
    p = parse_plan("; c\n  0.0: (a b) [1]\n", source="x.plan")
    span = p.steps[0].span
    assert (span.file, span.line, span.column) == ("x.plan", 2, 3)


@pytest.mark.parametrize("text, line, col, words", [
    ("(a b\n", 1, 5, "expected ')'"),
    ("(a)\nbogus\n", 2, 1, "expected '('"),
    ("(a)\n0 (b)\n", 2, 3, "expected ':'"),
    ("0: (a) [1\n", 1, 10, "expected ']'"),
    ("0: (a) [x]\n", 1, 9, "duration"),
    ("(a) junk\n", 1, 5, "unexpected text"),
    ("()\n", 1, 2, "action name"),
    ("0: (a) [1]\n(b)\n", 2, 1, "time prefix"),
    ("(a)\n  1: (b)\n", 2, 3, "time prefix"),
    ("(a) [2]\n", 1, 1, "no start time"),
    ("0: a\n", 1, 4, "expected '('"),
])
def test_syntax_errors_carry_line_and_column(text, line, col, words):
    with pytest.raises(PlanSyntaxError) as info:
        parse_plan(text, source="bad.plan")
    err = info.value
    assert (err.span.file, err.span.line, err.span.column) == ("bad.plan", line, col)
    assert words in str(err)
    assert str(err).startswith(f"bad.plan:{line}:{col}: ")
    assert "^" in err.render()


def test_read_plan_reports_missing_file(tmp_path):
    with pytest.raises(InputFileError):
        read_plan(tmp_path / "none.plan")


def test_format_sequential_and_temporal():
    seq = Plan((PlanStep("a", ("x",)), PlanStep("b", ())))
    assert format_plan(seq) == "(a x)\n(b)\n"
    tmp = Plan((PlanStep("a", ("x",), start=0.0, duration=1.0),
                PlanStep("b", (), start=1 / 3, duration=2 / 3)), temporal=True)
    assert format_plan(tmp) == "0.000: (a x) [1.000]\n0.333: (b) [0.667]\n"


def test_round_trip_with_thirds(tmp_path):
    third = float(Fraction(1, 3))
    plan = Plan(tuple(PlanStep("act", (f"o{i}",), start=i * third, duration=third)
                      for i in range(7)), temporal=True)
    path = tmp_path / "p.plan"
    write_plan(plan, path)
    once = read_plan(path)
    assert [s.start for s in once.steps] == [round(i * third, 3) for i in range(7)]
    write_plan(once, path)
    assert read_plan(path) == once  # written -> read is a fixed point after one rounding
    assert format_plan(read_plan(path)) == format_plan(plan)


def test_write_plan_is_atomic_and_leaves_no_temp_file(tmp_path, monkeypatch):
    path = tmp_path / "out.plan"
    path.write_text("(old)\n")
    plan = Plan((PlanStep("new", ()),))

    def boom(src, dst):
        raise OSError("disk full")
    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        write_plan(plan, path)
    assert path.read_text() == "(old)\n"            # the old file is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.plan"]
    monkeypatch.undo()
    write_plan(plan, path)
    assert path.read_text() == "(new)\n"


names = st.from_regex(r"[a-z][a-z0-9_-]{0,6}", fullmatch=True)
times = st.integers(0, 10**6).map(lambda n: n / 1000)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(names, st.lists(names, max_size=3), times, times), max_size=8),
       st.booleans())
def test_round_trip_property(rows, temporal):
    if temporal:
        steps = tuple(PlanStep(n, tuple(a), start=t, duration=d) for n, a, t, d in rows)
    else:
        steps = tuple(PlanStep(n, tuple(a)) for n, a, _, _ in rows)
    plan = Plan(steps, temporal=temporal and bool(rows), source="<plan>")
    assert parse_plan(format_plan(plan)) == plan
