"""GAConfig: five groups, flat keywords and attributes for the callers
(CLI, unified-planning engine, experiments) that pass fields by name."""

from __future__ import annotations

import pickle

import pytest

from planner.ga.config import Costs, GAConfig, Polishing, Search, Stopping


def test_flat_keywords_and_groups_make_the_same_config():
    flat = GAConfig(population=100, time_limit=30.0, p_goal=50.0, polish_starts=1)
    grouped = GAConfig(search=Search(population=100), stopping=Stopping(time_limit=30.0),
                       costs=Costs(p_goal=50.0), polishing=Polishing(polish_starts=1))
    assert flat == grouped and hash(flat) == hash(grouped)
    assert flat.population == flat.search.population == 100
    assert flat.time_limit == 30.0 and flat.p_goal == 50.0 and flat.balance_rate == 0.5
    assert flat.with_(population=60).search == Search(population=60)
    assert flat.with_(population=60).stopping == flat.stopping
    assert pickle.loads(pickle.dumps(flat)) == flat       # experiments send it to workers


def test_every_flat_name_reads_writes_and_is_recorded():
    cfg = GAConfig()
    names = GAConfig.field_names()
    assert len(names) == len(set(names)) == len(cfg.as_dict())
    for name in ("population", "generations", "time_limit", "objective", "agent_type",
                 "inactive_genes", "elite", "operators", "patience", "target_cost", "w_time",
                 "w_energy", "w_agents", "energy_fluent", "epsilon", "polish", "polish_every"):
        assert name in names
        assert cfg.as_dict()[name] == getattr(cfg, name)
    with pytest.raises(AttributeError):
        cfg.population = 5                                  # frozen


def test_unknown_and_invalid_fields_are_refused():
    with pytest.raises(TypeError, match="populaton"):
        GAConfig(populaton=10)
    with pytest.raises(TypeError, match="final_kicks.*planner.ga.search.local.LONG"):
        GAConfig(final_kicks=6)
    with pytest.raises(ValueError, match="repair_steps"):
        GAConfig(repair_steps=0)
    with pytest.raises(ValueError, match="generations"):
        GAConfig().with_(generations=-1)
