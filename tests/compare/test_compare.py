"""planner compare: every planner's row, validated by our validator and VAL."""

from __future__ import annotations

import pytest

from planner.compare import runners
from planner.compare.rows import Judge, Row, compare
from planner.compare.runners import RunStatus, missing_requirement, run_planner
from planner.compare.table import format_markdown, format_text, row_from_record, to_csv
from planner.compare.val import find_val
from tests.conftest import ROOT, instance

FAST_GA = {"population": 60, "generations": 150, "extend": "plan"}   # no improving to the limit


def _engines(*names: str) -> list[str]:
    return [n for n in names if missing_requirement(n) is None]


def _require(name: str) -> None:
    why = missing_requirement(name)
    if why is not None:
        pytest.skip(f"{name}: {why}")


@pytest.fixture(autouse=True)
def _at_root(monkeypatch):
    # module:function planners are imported in the child from the working folder
    monkeypatch.chdir(ROOT)


def _by_planner(rows: list[Row]) -> dict[str, Row]:
    return {r.planner: r for r in rows}


def _assert_accepted(row: Row) -> None:
    assert row.status == "solved", row
    assert row.valid is True, row
    if find_val() is not None:
        assert row.val_valid is True, row
    assert row.actions and row.actions > 0
    assert row.seconds is not None and row.seconds >= 0


@pytest.mark.parametrize("domain", ["gripper", "blocks"])
def test_classical_planners_beside_ours(domain):
    d, p = instance(domain, 1)
    rows = _by_planner(compare(d, p, ["genetic"] + _engines("fast-downward", "pyperplan"),
                               time_limit=30, ga_options=FAST_GA))
    _assert_accepted(rows["genetic"])
    for name in ("fast-downward", "pyperplan"):
        if name in rows:
            _assert_accepted(rows[name])
            assert rows[name].makespan == rows[name].actions  # sequential: length
    text = format_text(list(rows.values()))
    assert text.splitlines()[0].split()[:4] == ["planner", "status", "reader", "valid"]
    assert "genetic" in text and "solved" in text


def test_temporal_plans_beside_aries():
    _require("aries")
    d, p = instance("satellite-time-simple", 1)
    rows = _by_planner(compare(d, p, ["genetic", "aries", "fast-downward"], time_limit=30,
                               ga_options=FAST_GA))
    for name in ("genetic", "aries"):
        _assert_accepted(rows[name])
        # a temporal plan: the makespan is its latest end, the :metric total-time
        assert rows[name].metric == pytest.approx(rows[name].makespan)
        r = rows[name]
        # the first plan, the plan returned, the run, the process: in that order
        assert 0 <= r.first_seconds <= r.final_seconds <= r.seconds <= r.wall_seconds
    # aries answers once: its first plan is its answer
    assert rows["aries"].first_seconds == rows["aries"].final_seconds == rows["aries"].seconds
    if "fast-downward" in _engines("fast-downward"):
        fd = rows["fast-downward"]
        assert fd.status == "unsupported" and "continuous_time" in fd.note
        assert fd.actions is None and fd.valid is None


def test_anytime_times_of_the_genetic_planner_come_from_its_improvements():
    d, p = instance("satellite-time-simple", 2)
    # a limit past the generations: the planner improves until it, and returns there
    run = run_planner("genetic", d, p, time_limit=3, seed=1,
                      ga_options={"population": 60, "generations": 100})
    assert run.status is RunStatus.SOLVED
    assert run.first_seconds <= run.final_seconds <= run.seconds <= run.wall_seconds
    assert run.first_seconds < run.seconds   # it went on improving after its first plan


def test_a_genetic_run_killed_at_the_wall_keeps_its_last_plan():
    d, p = instance("satellite-time-simple", 2)
    # it would improve for 60 s; the wall (limit + grace) kills it after 12 s,
    # long after its first plan: the last plan it reported is the answer, as
    # the IPC takes the last plan a planner wrote by the limit
    (row,) = [Judge(d, p, use_val=False).row(
        run_planner("genetic", d, p, time_limit=60, seed=1, grace=-48))]
    assert row.status == "solved" and row.valid is True, row
    assert "killed after" in row.note and "its last plan" in row.note
    assert row.first_seconds <= row.final_seconds < row.wall_seconds
    assert row.seconds == 60


def test_lpg_takes_the_seed_and_the_others_none():
    assert runners.takes_seed("genetic") and runners.takes_seed("lpg")
    assert runners.takes_seed("tests.compare.fakes:wrong_plan")
    assert not runners.takes_seed("aries") and not runners.takes_seed("pyperplan")


@pytest.mark.parametrize("domain", ["gripper", "satellite-time-simple"])
def test_lpg_runs_as_its_own_program_with_its_seed(domain):
    _require("lpg")
    d, p = instance(domain, 1)
    # satellite-time-simple: up-lpg's wrapper refuses its makespan metric and
    # negative conditions, which LPG-td plans for
    (row,) = compare(d, p, ["lpg"], time_limit=10, seed=3)
    _assert_accepted(row)
    assert row.first_seconds == row.final_seconds == row.seconds <= row.wall_seconds
    if domain == "satellite-time-simple":   # its happenings 0.00025 s apart: checked so
        assert "separation 0.00025 s" in row.note
        assert row.metric == pytest.approx(row.makespan)


def test_hanging_planner_is_killed_with_a_timeout_row():
    d, p = instance("blocks", 1)
    run = run_planner("tests.compare.fakes:sleeper", d, p, time_limit=0.5, grace=1.0)
    assert run.status is RunStatus.TIMEOUT
    assert run.seconds == 0.5 and "killed" in run.reason


@pytest.mark.parametrize("fake, words", [("crasher", "exited with code 7"),
                                         ("raiser", "RuntimeError: planner bug")])
def test_crashing_planner_gets_an_error_row(fake, words):
    d, p = instance("blocks", 1)
    run = run_planner(f"tests.compare.fakes:{fake}", d, p, time_limit=5)
    assert run.status is RunStatus.ERROR and words in run.reason


def test_wrong_plan_is_flagged_by_both_validators():
    d, p = instance("blocks", 1)
    (row,) = compare(d, p, ["tests.compare.fakes:wrong_plan"], time_limit=5)
    assert row.status == "solved" and row.valid is False and not row.accepted
    assert "ours:" in row.note
    if find_val() is not None:
        assert row.val_valid is False


def test_missing_and_unknown_planners_get_rows(monkeypatch):
    monkeypatch.setitem(runners.ENGINES, "ghost", ("ghost", "up_ghost_engine_absent"))
    d, p = instance("blocks", 1)
    rows = _by_planner(compare(d, p, ["ghost", "nonsense"], time_limit=5))
    assert rows["ghost"].status == "not installed"
    assert "up-ghost-engine-absent" in rows["ghost"].note
    assert rows["nonsense"].status == "error" and "unknown planner" in rows["nonsense"].note


def test_default_planners_are_genetic_and_the_installed_engines():
    default = runners.parse_planners(None)
    assert default[0] == "genetic"
    assert all(missing_requirement(p) is None for p in default)
    assert runners.parse_planners("aries, genetic,aries") == ["aries", "genetic"]


def test_table_csv_round_trip_and_markdown():
    rows = [Row("genetic", "solved", True, None, 10.0, 6, 6.0, None, "", "", 0.4, 1.25, 11.5),
            Row("aries", "solved", True, True, 0.4, 9, 46.07, 46.07, "a | b", reader="planner"),
            Row("lpg", "unsupported", note="problem kind: makespan")]
    text = to_csv(rows)
    import csv, io
    back = [row_from_record(rec) for rec in csv.DictReader(io.StringIO(text))]
    assert back == rows
    md = format_markdown(rows)
    # first plan, plan returned, wall: the planner's own time (the limit) only in the CSV
    assert md.splitlines()[0].startswith("| planner | status | reader | valid (ours) | "
                                         "valid (VAL) | first (s) | final (s) | wall (s) | "
                                         "actions |")
    assert md.splitlines()[2].startswith("| genetic | solved | - | yes | - | 0.40 | 1.25 | "
                                         "11.50 | 6 |")
    assert md.splitlines()[3].startswith("| aries | solved | planner | yes | yes |")
    assert "a \\| b" in md
    # a CSV of before the three times reads, with them unknown
    old = "planner,status,valid,val_valid,seconds,actions,makespan,metric,note\n" \
          "aries,solved,true,true,0.4,9,46.07,46.07,\n"
    (row,) = [row_from_record(rec) for rec in csv.DictReader(io.StringIO(old))]
    assert row.seconds == 0.4 and row.first_seconds is None and row.wall_seconds is None


def test_row_invariants():
    with pytest.raises(ValueError):
        Row("x", "finished")
    with pytest.raises(ValueError):
        Row("x", "timeout", actions=3)
    with pytest.raises(ValueError):   # no plan, no first plan
        Row("x", "timeout", first_seconds=3.0)


def test_lpg_on_files_it_cannot_read_is_an_error_row():
    _require("lpg")
    from tests.conftest import IPC_EXTRA

    folder = IPC_EXTRA / "ipc-2000" / "schedule-adl-typed"
    if not (folder / "domain.pddl").is_file():
        pytest.skip(f"{folder} not found")
    (row,) = compare(folder / "domain.pddl", folder / "instances" / "instance-1.pddl", ["lpg"],
                     time_limit=5, use_val=False)
    assert row.status == "error" and "LPG-td exited with code 1" in row.note


def test_lpg_plan_files_read_as_ipc_plans():
    from planner.compare.lpg import plan_text

    sol = ("; Version LPG-td-1.4\n; Seed 3\n\n"
           "0.0003:   (SWITCH_ON INSTRUMENT0 SATELLITE0) [2.0000])\n"
           "5.0005:   (CALIBRATE SATELLITE0 INSTRUMENT0 GROUNDSTATION2) [5.0000])\n")
    assert plan_text(sol, durative=True) == (
        "0.0003: (switch_on instrument0 satellite0) [2.0000]\n"
        "5.0005: (calibrate satellite0 instrument0 groundstation2) [5.0000]\n")
    # without durations LPG-td numbers the steps by parallel layer: a sequence, stable
    sol = "1:   (MOVE ROOMA ROOMB) [1]\n0:   (PICK BALL4 ROOMA RIGHT) [1]\n" \
          "0:   (PICK BALL2 ROOMA LEFT) [1]\n"
    assert plan_text(sol, durative=False) == \
        "(pick ball4 rooma right)\n(pick ball2 rooma left)\n(move rooma roomb)\n"
