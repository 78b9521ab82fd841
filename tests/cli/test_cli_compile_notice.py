"""The first `planner solve` says on stderr that it compiles the kernel, and only then."""

from __future__ import annotations

from planner.cli import main
from planner.ga.sim import kernel
from tests.conftest import ROOT

SOLVE = ["solve", str(ROOT / "domains" / "blocksworld.pddl"),
         str(ROOT / "problems" / "blocksworld" / "p01.pddl"), "--seed", "1", "--generations", "5"]


def test_a_cold_cache_is_announced_once(capsys, monkeypatch):
    monkeypatch.setattr(kernel, "in_cache", lambda: False)
    main(SOLVE)
    err = capsys.readouterr().err
    assert err.count("planner: compiling the search kernel (first run only") == 1


def test_a_warm_cache_says_nothing(capsys):
    main(SOLVE)   # compiles if needed; the cache is warm afterwards
    capsys.readouterr()
    assert kernel.in_cache()
    main(SOLVE)
    assert "compiling" not in capsys.readouterr().err
