"""An edited kernel source is compiled again, though numba only checks the
file a function is defined in (``planner.ga.sim.stale``)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from planner.ga.sim import stale


def _tree(tmp_path: Path) -> tuple[list[Path], Path, Path]:
    src = tmp_path / "rules.py"
    src.write_text("X = 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    (cache / "kernel.evaluate_rows-1.py311.nbi").write_text("index")
    (cache / "kernel.evaluate_rows-1.py311.1.nbc").write_text("data")
    (cache / "kernel.cpython-311.pyc").write_text("bytecode")
    return [src], cache, cache / "numba-sources.sha256"


def test_an_edit_of_any_source_drops_the_compiled_cache(tmp_path):
    sources, cache, stamp = _tree(tmp_path)
    stale.drop_stale(sources, stamp)              # the first look records the digest
    (cache / "kernel.evaluate_rows-1.py311.nbi").write_text("index")
    assert not stale.drop_stale(sources, stamp)   # unchanged: the cache is kept
    assert (cache / "kernel.evaluate_rows-1.py311.nbi").exists()
    sources[0].write_text("X = 2\n")              # an edit of a callee's file
    assert stale.drop_stale(sources, stamp)
    assert sorted(p.name for p in cache.iterdir()) == ["kernel.cpython-311.pyc",
                                                       "numba-sources.sha256"]


@pytest.mark.skipif(bool(os.environ.get("NUMBA_CACHE_DIR")), reason="the user's cache folder")
def test_the_project_stamp_names_every_compiled_source():
    names = {p.relative_to(stale.PACKAGE).as_posix() for p in stale.project_sources()}
    assert {"ga/sim/rules.py", "ga/sim/kernel.py", "ga/sim/kernel22.py",
            "ga/sim/timeline.py", "ga/sim/repair.py", "ga/heuristics/relaxation.py",
            "grounding/timed.py"} <= names
    assert stale.STAMP.read_text() == stale.digest(stale.project_sources())
