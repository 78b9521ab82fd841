"""Gantt charts: the rows, lanes and energy curves, and the files drawn."""

from __future__ import annotations

import dataclasses

import pytest

from planner.api import load
from planner.errors import PlannerError
from planner.plans.plan import Plan
from planner.plans.planfile import parse_plan, read_plan
from planner.report.gantt import chart_rows, gantt, replay
from tests.conftest import ROOT, instance

pytest.importorskip("matplotlib")

UW = ROOT / "domains" / "underwater.pddl"
CASE = ROOT / "problems" / "underwater" / "case-study.pddl"
CASE_PLAN = ROOT / "problems" / "underwater" / "case-study.plan"
SAT_PLAN = ROOT / "tests" / "fixtures" / "plans" / "satellite-time-simple-1.plan"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def case():
    return load(UW, CASE), read_plan(CASE_PLAN)


@pytest.fixture(scope="module")
def satellite():
    d, p = instance("satellite-time-simple", 1)
    return load(d, p), read_plan(SAT_PLAN)


@pytest.fixture(scope="module")
def blocks():
    return (load(ROOT / "domains" / "blocksworld.pddl", ROOT / "problems" / "blocksworld" / "p01.pddl"),
            read_plan(ROOT / "problems" / "blocksworld" / "p01.plan"))


# ------------------------------------------------------------------ rows
def test_case_study_has_a_row_per_auv_with_every_step_once(case):
    loaded, plan = case
    chart = chart_rows(loaded.task, plan)
    assert chart.by_agent and chart.agent_type == "auv" and chart.temporal
    assert [r.name for r in chart.rows] == ["auv1", "auv2", "auv3", "auv4", "auv5"]
    steps = sorted(b.step for r in chart.rows for b in r.bars)
    assert steps == list(range(len(plan)))
    for r in chart.rows:
        assert all(plan.steps[b.step].args[0] == r.name for b in r.bars)
        assert r.name not in " ".join(b.label for b in r.bars).split()
    assert chart.end == pytest.approx(loaded.validate(plan).makespan)


def test_overlapping_steps_of_one_agent_get_different_lanes(case):
    loaded, plan = case
    auv1 = chart_rows(loaded.task, plan).rows[0]
    assert auv1.lanes == 2
    lane = {b.label: b.lane for b in auv1.bars}
    assert lane["scan-area area-a site-a"] != lane["take-image wreck-a site-a"]
    for a in auv1.bars:
        for b in auv1.bars:
            if a is not b and a.start < b.end and b.start < a.end:
                assert a.lane != b.lane, (a.label, b.label)


def test_lanes_are_as_few_as_the_overlap_needs():
    from planner.report.gantt import _lanes
    lane, n = _lanes([(0, 10), (2, 4), (3, 5), (10, 12), (4.5, 6)])
    assert n == 3 and lane[0] != lane[1] != lane[2] != lane[0]
    assert lane[3] == lane[0]  # touching is not overlapping
    assert _lanes([]) == ([], 1)


def test_battery_curve_is_the_validators_and_falls_at_task_ends(case):
    loaded, plan = case
    chart = chart_rows(loaded.task, plan)
    final = loaded.validate(plan).final_state
    for r in chart.rows:
        assert r.energy_fluent == f"(battery {r.name})"
        i = loaded.task.fluents.index(("battery", (r.name,)))
        assert r.energy_initial == loaded.task.init_values[i]
        assert r.energy_final == pytest.approx(final.values[i])
        levels = [v for _, v in r.energy]
        assert levels == sorted(levels, reverse=True)
        ends = {round(b.end, 6) for b in r.bars}
        drops = [t for (t, v), (_, u) in zip(r.energy[1:], r.energy) if v < u]
        assert drops and all(round(t, 6) in ends for t in drops)
    auv5 = chart.rows[4]
    assert (auv5.energy_initial, round(auv5.energy_final, 2)) == (150.0, 72.93)


def test_energy_fluent_can_be_named_or_absent(case):
    loaded, plan = case
    assert chart_rows(loaded.task, plan, energy_fluent="BATTERY").rows[0].energy
    none = chart_rows(loaded.task, plan, energy_fluent="fuel")
    assert all(not r.energy and r.energy_fluent is None for r in none.rows)


def test_replay_of_a_short_plan():
    loaded = load(UW, ROOT / "problems" / "underwater" / "one-auv.pddl")
    plan = parse_plan("0.000: (goto-below-surface auv1 l0 l1) [100.000]\n"
                      "10.000: (take-image auv1 o0 l0) [60.000]\n")
    i = loaded.task.fluents.index(("battery", ("auv1",)))
    trace = [(t, float(v[0])) for t, v in replay(loaded.task, plan, [i])]
    # initial; the starts change nothing; the image draws 0.3 * 0.1 kW * 60 s
    # at its end (70), the move 0.1 kW * 100 s at its end (100)
    assert [t for t, _ in trace] == [0.0, 0.0, 10.0, 70.0, 100.0]
    assert [round(v, 6) for _, v in trace] == [10000.0, 10000.0, 10000.0, 9998.2, 9988.2]


def test_planner_agent_wins_over_the_arguments(case):
    loaded, plan = case
    first = dataclasses.replace(plan.steps[0], agent="auv5")
    moved = Plan((first,) + plan.steps[1:], temporal=True)
    chart = chart_rows(loaded.task, moved)
    assert 0 in [b.step for b in chart.rows[4].bars]
    assert 0 not in [b.step for b in chart.rows[0].bars]


def test_satellite_rows_are_the_satellites(satellite):
    loaded, plan = satellite
    chart = chart_rows(loaded.task, plan)
    sats = [n for n, t in loaded.task.objects if "satellite" in t]
    assert chart.agent_type == "satellite"
    assert [r.name for r in chart.rows] == sats
    assert sum(len(r.bars) for r in chart.rows) == len(plan)
    assert all(not r.energy for r in chart.rows)


def test_sequential_plan_without_agents_has_a_row_per_action(blocks):
    loaded, plan = blocks
    chart = chart_rows(loaded.task, plan)
    assert not chart.by_agent and not chart.temporal
    assert {r.name for r in chart.rows} == {s.name for s in plan.steps}
    bars = sorted((b for r in chart.rows for b in r.bars), key=lambda b: b.step)
    assert [(b.start, b.end) for b in bars] == [(k, k + 1) for k in range(len(plan))]
    assert chart.end == len(plan)


# --------------------------------------------------------------- drawing
def test_case_study_chart_is_a_png(case, tmp_path):
    loaded, plan = case
    out = gantt(loaded.task, plan, tmp_path / "case.png", title="case study")
    assert out == tmp_path / "case.png"
    assert out.read_bytes()[:8] == PNG_MAGIC
    assert [p.name for p in tmp_path.iterdir()] == ["case.png"]  # no temp file left


def test_satellite_chart_png_and_sequential_svg(satellite, blocks, tmp_path):
    loaded, plan = satellite
    assert gantt(loaded.task, plan, tmp_path / "sat.PNG").read_bytes()[:8] == PNG_MAGIC
    loaded, plan = blocks
    svg = gantt(loaded.task, plan, tmp_path / "bw.svg").read_text()
    assert "<svg" in svg and "pick-up" in svg


def test_empty_plan_still_draws(blocks, tmp_path):
    loaded, _ = blocks
    out = gantt(loaded.task, Plan(()), tmp_path / "empty.png")
    assert out.read_bytes()[:8] == PNG_MAGIC


def test_unknown_suffix_is_refused_before_drawing(case, tmp_path):
    loaded, plan = case
    with pytest.raises(PlannerError, match="unknown format"):
        gantt(loaded.task, plan, tmp_path / "chart.pdf")
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- colours
def test_an_action_has_one_colour_in_every_chart_of_its_domain(case):
    from planner.report.gantt import bar_colors, color_slots

    loaded, plan = case
    whole = bar_colors(chart_rows(loaded.task, plan))
    # a plan of a few steps, whose names sort differently among themselves
    part = Plan(tuple(s for s in plan.steps if s.name in ("take-image", "scan-area")),
                temporal=True)
    some = bar_colors(chart_rows(loaded.task, part))
    assert set(some) == {"take-image", "scan-area"}
    assert all(some[n] == whole[n] for n in some)
    slots = color_slots(loaded.task.schemas)
    assert len(set(slots.values())) == len(loaded.task.schemas) <= 20   # no two alike
    assert color_slots(loaded.task.schemas) == slots                       # stable


def test_the_battery_label_says_it_is_the_end_level(case, tmp_path):
    loaded, plan = case
    svg = gantt(loaded.task, plan, tmp_path / "case.svg").read_text()
    final = chart_rows(loaded.task, plan).rows[0].energy_final
    assert f"end level {final:.0f} (" in svg


# --------------------------------------------------- timed initial literals
def _ipc_chart(variant: str):
    from tests.conftest import ipc_extra
    d, p = ipc_extra(f"ipc-2004/{variant}")
    loaded = load(d, p)
    plan = read_plan(ROOT / "tests" / "fixtures" / "plans" / f"{variant}-1.plan")
    return loaded.task, chart_rows(loaded.task, plan)


def test_a_window_of_an_agent_is_a_band_on_its_row():
    task, chart = _ipc_chart("satellite-complex-time-windows-strips")
    (mark,) = chart.timed
    assert (mark.fact, mark.row, mark.kind) == ("(active window0 satellite0)", "satellite0",
                                                "window")
    assert (mark.start, mark.end) == (143.0, 223.04)
    assert [r.name for r in chart.rows] == ["satellite0"]


def test_deadlines_without_an_agent_get_a_row_of_their_own():
    task, chart = _ipc_chart("pipesworld-no-tankage-temporal-deadlines-strips")
    assert chart.rows[0].name == "timed literals" and chart.rows[0].lanes == 2
    assert {(m.fact, m.kind, m.start, m.end, m.lane) for m in chart.timed} == {
        ("(deliverable b2)", "deadline", 0.0, 6.12, 0), ("(deliverable b5)", "deadline", 0.0, 6.12, 1)}
    assert chart.end >= 6.12


def test_airport_windows_and_lone_literals(tmp_path):
    task, chart = _ipc_chart("airport-temporal-time-windows-strips")
    kinds = {(m.kind, m.start, m.end) for m in chart.timed}
    assert ("window", 34.0, 64.0) in kinds      # (blocked ... dummy_landing_airplane)
    assert {m.row for m in chart.timed} == {"dummy_landing_airplane"}
    pytest.importorskip("matplotlib")
    from planner.plans.planfile import read_plan as rp
    plan = rp(ROOT / "tests" / "fixtures" / "plans" / "airport-temporal-time-windows-strips-1.plan")
    out = gantt(task, plan, tmp_path / "c.svg")
    assert "dummy_landing_airplane" in out.read_text()


# ------------------------------------------------- what the picture says
def _texts(fig, gid_prefix: str) -> dict[str, str]:
    return {t.get_gid(): t.get_text() for ax in fig.axes for t in ax.texts
            if (t.get_gid() or "").startswith(gid_prefix)}


def test_every_bar_text_names_its_action_and_every_action_is_in_the_legend(case, satellite):
    """A box reads as its action: its text (inside, or beside a box too
    short for it) starts with the action's name, never the arguments
    alone; a box with no room for any text is known by its legend colour."""
    from planner.report.gantt import figure

    for loaded, plan in (case, satellite):
        chart = chart_rows(loaded.task, plan)
        fig = figure(chart)
        texts = _texts(fig, "bar-label-")
        for row in chart.rows:
            for b in row.bars:
                text = texts.get(f"bar-label-{b.step}")
                assert text is None or text == b.name or text.startswith(b.name + " "), \
                    (b, text)
        legend = {t.get_text() for t in fig.legends[0].get_texts()}
        assert {b.name for r in chart.rows for b in r.bars} <= legend


def test_short_steps_are_labelled_beside_their_box(case):
    """The case study's status reports (30 s of a 2838 s plan) are slivers:
    where their lane is free they are named beside the box."""
    from planner.report.gantt import figure

    loaded, plan = case
    chart = chart_rows(loaded.task, plan)
    texts = _texts(figure(chart), "bar-label-")
    reports = [b for r in chart.rows for b in r.bars if b.name == "comm-status-report"]
    assert reports and all(texts.get(f"bar-label-{b.step}") == "comm-status-report"
                           for b in reports)


def test_the_energy_axis_spans_the_levels_so_drops_show(case):
    """The energy curve fills the band above the bars from its lowest to
    its highest level (on an axis from 0, auv1's 9 % drain was a pixel)
    and the axis' ticks are those levels."""
    from planner.report.gantt import figure

    loaded, plan = case
    chart = chart_rows(loaded.task, plan)
    fig = figure(chart)
    twins = [ax for ax in fig.axes if ax.get_gid() == "energy-axis"]
    assert len(twins) == len(chart.rows) == 5
    for row, tw in zip(chart.rows, twins):
        levels = [v for _, v in row.energy]
        lo, hi = tw.get_ylim()
        assert (max(levels) - min(levels)) / (hi - lo) > 0.2      # auv1: 3600 -> 3287
        assert lo < min(levels) < max(levels) < hi
        assert list(tw.get_yticks()) == [min(levels), max(levels)]
        # the curve is drawn above the bars: its lowest level above every bar's top
        bar_axes = next(ax for ax in fig.axes if tw.bbox.bounds == ax.bbox.bounds
                        and ax is not tw)
        bar_top = max(p.get_y() + p.get_height() for p in bar_axes.patches
                      if (p.get_gid() or "").startswith("bar-"))
        to_display = tw.transData.transform((0, min(levels)))[1]
        assert to_display > bar_axes.transData.transform((0, bar_top))[1]


def test_battery_percentages_are_of_the_level_at_the_start(case):
    from planner.report.gantt import figure

    loaded, plan = case
    fig = figure(chart_rows(loaded.task, plan))
    labels = sorted(_texts_all(fig, "energy-label"))
    # auv1 starts at 3600 and ends at 3287.15: 91 %
    assert "end level 3287 (91% of 3600 at start)" in labels


def _texts_all(fig, gid: str) -> list[str]:
    return [t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid() == gid]


def test_replan_chart_percentages_are_of_the_missions_start_on_both_rows(case):
    """After the battery event (auv1 at 0.7 of its level at T = 1000), the
    new row's percentage is of the 3600 the mission started with, as the
    old row's is, not of the level at T; both rows share one energy scale."""
    from planner import api
    from planner.pddl.event import read_event
    from planner.report.gantt import figure
    from planner.report.replan_chart import replan_chart

    loaded, plan = case
    event = read_event(ROOT / "problems" / "underwater" / "events" / "battery-low.pddl")
    out = api.replan(loaded, plan, 1000.0, event=event, seed=1)
    assert out.solved
    chart = replan_chart(loaded.task, plan, out.state.task, out.scheduled, 1000.0)
    old, new = chart.rows[0], chart.rows[1]
    assert (old.name, new.name) == ("auv1 · old", "auv1 · new")
    assert old.energy_reference == new.energy_reference == 3600.0
    assert new.energy_fraction == pytest.approx(new.energy_final / 3600.0)
    assert round(100 * new.energy_fraction) == 63     # 95 % of its level at T
    fig = figure(chart, now=1000.0)
    labels = _texts_all(fig, "energy-label")
    assert f"end level {new.energy_final:.0f} ({100 * new.energy_final / 3600:.0f}% of 3600 " \
           f"at start)" in labels
    twins = [ax for ax in fig.axes if ax.get_gid() == "energy-axis"]
    assert twins[0].get_ylim() == twins[1].get_ylim()
