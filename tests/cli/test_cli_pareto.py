"""`planner solve --objective pareto` as a user meets it (issue 13): a front
of plans written as PLAN-1, PLAN-2, ..., each valid under VAL, their values
in a table or JSON, and bad objectives refused with exit 2."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

from planner.cli import main
from planner.ga.search import pareto
from tests.conftest import ROOT

DOMAIN = str(ROOT / "domains" / "underwater.pddl")
TWO_AUV = str(ROOT / "tests" / "fixtures" / "pareto" / "two-auv.pddl")
SMALL = ("--population", "30", "--generations", "15", "--quiet")


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """One small run, shared: -o, --json, --front-plot and two weighted points."""
    d = tmp_path_factory.mktemp("front")
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        code = main(["solve", DOMAIN, TWO_AUV, "--objective", "pareto", *SMALL,
                     "--energy-fluent", "battery", "-o", str(d / "P"), "--json",
                     "--front-plot", str(d / "front.png"), "--weighted-points", "1:0,0:1"])
    return code, json.loads(out.getvalue()), d


def test_json_lists_the_front_and_the_weighted_runs(solved):
    code, data, d = solved
    assert code == 0 and data["status"] == "solved" and data["objectives"] == ["makespan", "energy"]
    assert len(data["front"]) >= 2
    for k, row in enumerate(data["front"]):
        assert set(row) == {"plan", "file", "valid", "actions", "makespan", "energy"}
        assert row["plan"] == k + 1 and row["file"] == str(d / f"P-{k + 1}") and row["valid"]
    assert [w["w_time"] for w in data["weighted"]] == [1.0, 0.0]
    cmp = data["comparison"]
    assert len(cmp["covered"]) == 2 and cmp["front_hypervolume"] > 0 < cmp["points_hypervolume"]
    assert all(isinstance(c, bool) for c in cmp["covered"])
    assert (d / "front.png").stat().st_size > 0


def test_front_is_mutually_non_dominated_and_sorted(solved):
    _, data, _ = solved
    F = np.array([[r["makespan"], r["energy"]] for r in data["front"]])
    assert pareto.non_dominated(F).all()
    assert (np.diff(F[:, 0]) > 0).all() and (np.diff(F[:, 1]) < 0).all()


def test_every_written_plan_is_valid_under_val(solved, val):
    _, data, d = solved
    assert sorted(p.name for p in d.glob("P-*")) == sorted(f"P-{r['plan']}" for r in data["front"])
    for row in data["front"]:
        verdict = val(DOMAIN, TWO_AUV, Path(row["file"]).read_text())
        assert verdict.valid


@pytest.mark.parametrize("objectives, words", [
    ("makespan", "two or three distinct names"),
    ("makespan,risk", "unknown objective 'risk'"),
    ("makespan,velocity", "unknown objective 'velocity'"),     # static: folded away
    ("makespan,makespan", "two or three distinct names"),
])
def test_bad_objectives_exit_2_with_a_message(capsys, tmp_path, objectives, words):
    code = main(["solve", DOMAIN, TWO_AUV, "--objective", "pareto", "--objectives", objectives,
                 *SMALL, "-o", str(tmp_path / "P")])
    err = capsys.readouterr().err
    assert code == 2 and words in err and "Traceback" not in err
    assert "hint: makespan, energy or a numeric fluent: battery" in err
    assert not list(tmp_path.iterdir())


def test_bad_weight_pairs_exit_2(capsys):
    code = main(["solve", DOMAIN, TWO_AUV, "--objective", "pareto", "--weighted-points", "1-0",
                 *SMALL])
    assert code == 2 and "bad weight pair '1-0'" in capsys.readouterr().err


def test_front_options_need_the_pareto_objective(capsys):
    code = main(["solve", DOMAIN, TWO_AUV, "--objectives", "makespan,energy", *SMALL])
    assert code == 2 and "--objectives needs --objective pareto" in capsys.readouterr().err
