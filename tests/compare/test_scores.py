"""IPC quality and agile scores, seed spreads and the best-known costs file."""

from __future__ import annotations

import math

import pytest

from planner.compare import benchmark as bm
from planner.compare import scores
from planner.compare.rows import Row
from planner.errors import InputFileError


def _run(n, planner, cost=None, first=None, seed=None, status="solved", valid=True):
    """A run of domain d; ``cost`` None: unsolved (``status`` says how)."""
    if cost is None:
        return bm.Run("d", n, Row(planner, "unsolved" if status == "solved" else status), seed)
    return bm.Run("d", n, Row(planner, status, valid, None, 10.0, 3, cost, None,
                              first_seconds=first, final_seconds=first), seed)


def test_quality_score_is_best_over_cost_and_zero_unsolved():
    assert scores.quality_score(20.0, 10.0) == 0.5
    assert scores.quality_score(10.0, 10.0) == 1.0
    assert scores.quality_score(None, 10.0) == 0.0
    assert scores.quality_score(0.0, 0.0) == 1.0          # an empty plan, goal already true
    assert scores.quality_score(8.0, 10.0) == 1.0         # a reference above the cost


def test_agile_score_ipc_2014():
    # 1 / (1 + log10(T / T*)), times under 1 s counted as 1 s
    assert scores.agile_score(10.0, 1.0) == pytest.approx(0.5)
    assert scores.agile_score(100.0, 10.0) == pytest.approx(0.5)
    assert scores.agile_score(100.0, 1.0) == pytest.approx(1 / 3)
    assert scores.agile_score(5.0, 0.3) == pytest.approx(1 / (1 + math.log10(5)))  # T* -> 1 s
    assert scores.agile_score(0.9, 0.1) == 1.0            # within 1 s: full score
    assert scores.agile_score(3.0, 3.0) == 1.0            # the fastest
    assert scores.agile_score(None, 1.0) == 0.0


def test_domain_scores_by_hand_seeds_averaged():
    runs = [  # instance 1: best cost 10 (b), fastest first plan 2 s (a seed 1)
        _run(1, "a", cost=20.0, first=2.0, seed=1), _run(1, "a", cost=10.0, first=20.0, seed=2),
        _run(1, "b", cost=10.0, first=4.0),
        # instance 2: only a seed 1 solves it; a seed 2's plan is rejected
        _run(2, "a", cost=5.0, first=0.5, seed=1), _run(2, "a", cost=4.0, first=0.4, seed=2,
                                                         valid=False),
        _run(2, "b", status="timeout")]
    got = scores.domain_scores(runs)
    # a: instance 1 (10/20 + 10/10) / 2 = 0.75, instance 2 (1 + 0) / 2 = 0.5
    assert got[("d", "a")].quality == pytest.approx(1.25)
    assert got[("d", "b")].quality == pytest.approx(1.0)
    # agile, T* = 2 s on instance 1 and 0.5 s (1 s) on 2:
    # a: (1 + 1 / (1 + log10(10))) / 2 + (1 + 0) / 2 = 0.75 + 0.5
    assert got[("d", "a")].agile == pytest.approx(1.25, abs=1e-4)
    # b: 1 / (1 + log10(2)), and 0 for its timeout
    assert got[("d", "b")].agile == pytest.approx(1 / (1 + math.log10(2)), abs=1e-4)


def test_best_known_costs_lower_the_reference():
    runs = [_run(1, "a", cost=20.0, first=1.0), _run(1, "b", cost=40.0, first=1.0)]
    assert scores.domain_scores(runs)[("d", "a")].quality == 1.0
    got = scores.domain_scores(runs, {("d", 1): 10.0, ("d", 9): 1.0})
    assert got[("d", "a")].quality == 0.5 and got[("d", "b")].quality == 0.25
    # a best known cost above a plan found: the plan is the reference
    assert scores.domain_scores(runs, {("d", 1): 30.0})[("d", "a")].quality == 1.0


def test_summary_has_the_scores_and_the_spread_over_seeds():
    runs = [_run(1, "a", cost=c, first=t, seed=s)
            for s, (c, t) in enumerate([(10.0, 1.0), (12.0, 2.0), (14.0, 3.0), (16.0, 4.0),
                                        (18.0, 5.0)], start=1)]
    runs.append(_run(1, "a", seed=6))                                  # unsolved
    (rec,) = scores.seed_spreads(runs)
    assert (rec["seeds"], rec["solved"]) == (6, 5)
    # inclusive quartiles of 10..18 by 2: Q1 12, Q3 16
    assert (rec["cost_median"], rec["cost_iqr"], rec["cost_best"], rec["cost_worst"]) == \
        (14.0, 4.0, 10.0, 18.0)
    assert (rec["first_median"], rec["first_iqr"], rec["first_best"], rec["first_worst"]) == \
        (3.0, 2.0, 1.0, 5.0)
    (s,) = bm.summarize(runs)
    assert (s["instances"], s["seeds"], s["runs"], s["solved"]) == (1, 6, 6, 5)
    assert s["quality_score"] == pytest.approx((1 + 10 / 12 + 10 / 14 + 10 / 16 + 10 / 18) / 6,
                                               abs=1e-4)
    text = bm.format_spreads(scores.seed_spreads(runs))
    assert "5/6" in text and "14 (4) 10-18" in text and "3 (2) 1-5" in text
    assert scores.spread([7.0]) == {"median": 7.0, "iqr": 0.0, "best": 7.0, "worst": 7.0}


def test_read_best_known_and_its_errors(tmp_path):
    good = tmp_path / "best.csv"
    good.write_text("domain,instance,cost\nsatellite,1,41.2\nsatellite,instance-2,60\n"
                    "\nsatellite,1,40\n")
    assert scores.read_best_known(good) == {("satellite", 1): 40.0, ("satellite", 2): 60.0}
    cases = {"domain,instance,cost\nsatellite,one,41\n": (2, 11, "is not a number"),
             "domain,instance,cost\nsatellite,1,cheap\n": (2, 13, "cost 'cheap'"),
             "domain,instance,cost\nsatellite,1,-3\n": (2, 13, "at least 0"),
             "domain,instance,cost\nsatellite,1\n": (2, 12, "2 cells"),
             "domain,number,cost\n": (1, 1, "no column instance")}
    for text, (line, col, words) in cases.items():
        bad = tmp_path / "bad.csv"
        bad.write_text(text)
        with pytest.raises(InputFileError, match=words) as err:
            scores.read_best_known(bad)
        assert (err.value.span.line, err.value.span.column) == (line, col), text
        assert str(err.value).startswith(f"{bad}:{line}:{col}: ")
    with pytest.raises(InputFileError, match="file not found"):
        scores.read_best_known(tmp_path / "absent.csv")


def test_scores_plot_is_written(tmp_path):
    pytest.importorskip("matplotlib")
    runs = [_run(1, "a", cost=10.0, first=1.0, seed=1), _run(1, "b", cost=20.0, first=3.0)]
    paths = bm.plot(runs, tmp_path, bm.summarize(runs))
    assert [p.name for p in paths] == ["solved_vs_time.png", "makespan_ratio.png", "scores.png"]
    assert (tmp_path / "scores.png").stat().st_size > 1000
