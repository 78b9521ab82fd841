"""Bloat control: the per-gene cost and the agent-gene cleanup were measured
to be of no use with the defaults (docs/tuning.md) and are gone; a run
that asks for them is told so instead of silently running without them."""

from __future__ import annotations

import pytest

from planner.ga.config import GAConfig


@pytest.mark.parametrize("name", ["gene_cost", "compact_rate"])
def test_a_removed_bloat_knob_is_refused_with_the_reason(name):
    with pytest.raises(TypeError, match=rf"no field '{name}' \(removed: .*docs/tuning.md"):
        GAConfig(**{name: 0.1})
    with pytest.raises(TypeError, match=name):
        GAConfig().with_(**{name: 0.1})
