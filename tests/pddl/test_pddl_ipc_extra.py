"""Real IPC files (../shared/ipc-extra) that were refused and are valid PDDL.

Each quirk of issue 11 on the file that shows it: accepted as VAL and Fast
Downward accept it, with a warning at its position, or refused where the
unsupported feature is *used* (not where a requirement names it).  Skipped
when the folder is absent.
"""

from __future__ import annotations

import pytest

from planner import api
from planner.errors import UnsupportedRequirementError
from planner.pddl import load
from tests.conftest import ipc_extra

#: variants whose :types use a parent type never declared, and that parent
UNDECLARED_PARENT = [
    ("ipc-2002/settlers-numeric-automatic", "store", 3, 27),
    ("ipc-2004/settlers-strips", "store", 3, 27),
    ("ipc-2006/tpp-metric-time", "place", 6, 24),
    ("ipc-2008/crew-planning-temporal-satisficing-strips", "objects", 4, 32),
    ("ipc-2011/temporal-machine-shop-temporal-satisficing", "piece", 6, 46),
    ("ipc-2014/map-analyzer-temporal-satisficing", "vehicle", 4, 8),
]


def _warning(warnings, fragment):
    found = [w for w in warnings if fragment in w.message]
    assert found, [str(w) for w in warnings]
    return found[0]


@pytest.mark.parametrize("variant,parent,line,column", UNDECLARED_PARENT,
                         ids=[v[0].split("/")[1] for v in UNDECLARED_PARENT])
def test_undeclared_parent_type_is_accepted(variant, parent, line, column):
    d, p = ipc_extra(variant)
    loaded = api.load(d, p)
    w = _warning(loaded.warnings, f"type '{parent}' (parent of ")
    assert "taken as a subtype of 'object'" in w.message
    assert (w.span.file, w.span.line, w.span.column) == (str(d), line, column)
    assert loaded.task.num_actions > 0


def test_type_declared_with_two_parents_is_accepted():
    d, p = ipc_extra("ipc-2006/storage-propositional")
    loaded = api.load(d, p)
    w = _warning(loaded.warnings, "type 'area' declared twice")
    assert (w.span.line, w.span.column) == (9, 2)
    types = dict(loaded.task.objects)
    area = next(name for name, own in types.items() if "storearea" in own)
    assert {"area", "surface"} <= set(types[area])


def test_object_declared_with_two_types_is_accepted():
    d, p = ipc_extra("ipc-2011/temporal-machine-shop-temporal-satisficing")
    loaded = api.load(d, p)
    w = _warning(loaded.warnings, "object 'kiln0' declared twice")
    assert (w.span.file, w.span.line) == (str(p), 5)
    assert {"kiln8", "kiln20"} <= set(dict(loaded.task.objects)["kiln0"])


def test_requirement_named_but_not_used_is_accepted():
    d, p = ipc_extra("ipc-1998/logistics-round-1-adl")
    domain, _ = load(d, p)
    assert "domain-axioms" in domain.requirements
    assert api.load(d, p).task.num_actions > 0


def test_repeated_predicate_parameter_is_accepted():
    d, p = ipc_extra("ipc-2000/logistics-strips-untyped")
    loaded = api.load(d, p)
    w = _warning(loaded.warnings, "parameter '?obj' declared twice")
    assert (w.span.line, w.span.column) == (14, 12)
    assert loaded.task.num_actions > 0


def test_in_package_is_skipped_and_vars_planned_as_parameters():
    # VAL refuses this domain ("Problem in domain definition", for :vars);
    # the project plans them as parameters and says so where they are
    d, p = ipc_extra("ipc-1998/mystery-round-1-adl")
    domain, _problem = load(d, p)
    overcome = next(a for a in domain.actions if a.name == "overcome")
    assert [v.name for v in overcome.local_vars] == ["?n", "?s1", "?s2"]
    assert len(overcome.parameters) == 5
    w = _warning(domain.warnings, "its :vars (?n ?s1 ?s2)")
    assert (w.span.line, w.span.column) == (18, 15)


@pytest.mark.parametrize("variant,derived,timed", [
    ("ipc-2004/psr-middle-derived-predicates-strips", 503, 0),
    ("ipc-2004/promela-optical-telegraph-derived-predicates-strips", 160, 0),
    ("ipc-2004/pipesworld-no-tankage-temporal-deadlines-strips", 0, 2),
    ("ipc-2004/airport-temporal-time-windows-strips", 0, 28),
], ids=["psr-derived", "promela-derived", "pipesworld-deadlines", "airport-windows"])
def test_pddl22_files_load(variant, derived, timed):
    """Derived predicates and timed initial literals (once refused) load."""
    d, p = ipc_extra(variant)
    domain, problem = load(d, p)
    assert (len(domain.derived), len(problem.timed_init)) == (derived, timed)