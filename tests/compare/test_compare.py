"""planner compare: every planner's row, validated by our validator and VAL."""

from __future__ import annotations

import pytest

from planner.compare import runners
from planner.compare.rows import Row, compare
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
    if "fast-downward" in _engines("fast-downward"):
        fd = rows["fast-downward"]
        assert fd.status == "unsupported" and "continuous_time" in fd.note
        assert fd.actions is None and fd.valid is None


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
    rows = [Row("genetic", "solved", True, None, 1.25, 6, 6.0, None, ""),
            Row("aries", "solved", True, True, 0.4, 9, 46.07, 46.07, "a | b", reader="planner"),
            Row("lpg", "unsupported", note="problem kind: makespan")]
    text = to_csv(rows)
    import csv, io
    back = [row_from_record(rec) for rec in csv.DictReader(io.StringIO(text))]
    assert back == rows
    md = format_markdown(rows)
    assert md.splitlines()[2].startswith("| genetic | solved | - | yes | - | 1.25 | 6 | 6 |")
    assert md.splitlines()[3].startswith("| aries | solved | planner | yes | yes |")
    assert "a \\| b" in md


def test_row_invariants():
    with pytest.raises(ValueError):
        Row("x", "finished")
    with pytest.raises(ValueError):
        Row("x", "timeout", actions=3)
