"""The cold compile's second core: the child must compile exactly what the
search would, or its work is lost (the search then compiles it again)."""

from __future__ import annotations

from planner import api
from planner.ga import GAConfig
from planner.ga.sim import kernel, warmup
from planner.ga.sim.fitness import prepare
from tests.conftest import ROOT

BW = (str(ROOT / "domains" / "blocksworld.pddl"),
      str(ROOT / "problems" / "blocksworld" / "p01.pddl"))


def _cached_signatures(disp) -> list:
    magic = disp.targetctx.codegen().magic_tuple()
    return [key[0] for key in disp._cache._cache_file._load_index() if key[1] == magic]


def test_the_child_compiles_the_signatures_the_search_uses():
    loaded = api.load(*BW)
    api.solve(loaded, GAConfig(population=10, generations=2), seed=0)   # fills the cache
    model = prepare(loaded.task, GAConfig())
    predicted = warmup.signatures(model)
    assert set(predicted) == set(warmup.ASIDE + warmup.HERE)
    for name, sig in predicted.items():
        # a wrong prediction would leave two entries (the child's and the search's)
        assert _cached_signatures(getattr(kernel, name)) == [sig], name
    assert len(_cached_signatures(kernel.insert_achievers)) == 1


def test_no_child_when_the_kernels_are_cached():
    loaded = api.load(*BW)
    api.solve(loaded, GAConfig(population=10, generations=2), seed=0)
    warmup.start(prepare(loaded.task, GAConfig()), None)
    assert warmup._child is None
    warmup.join()   # nothing to wait for
