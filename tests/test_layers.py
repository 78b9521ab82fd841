"""Issue 9 item 5: the layers import one way (pddl -> grounding -> ga -> plans),
as docs/design.md draws them; in particular `ga` imports nothing from `plans`
(scheduling and validation happen in `api.solve`)."""

from __future__ import annotations

import ast

import pytest

from tests.conftest import ROOT

#: what each layer may not import
FORBIDDEN = {"pddl": {"grounding", "ga", "plans", "api"},
             "grounding": {"ga", "plans", "api"},
             "ga": {"plans", "api", "report", "compare"},
             "plans": {"ga", "api", "report", "compare"}}


def _imported_layers(layer: str) -> dict[str, set[str]]:
    found: dict[str, set[str]] = {}
    for path in sorted((ROOT / "planner" / layer).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([node.module] if isinstance(node, ast.ImportFrom) and node.module else
                     [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            for name in names:
                parts = name.split(".")
                if parts[0] == "planner" and len(parts) > 1:
                    found.setdefault(parts[1], set()).add(path.name)
    return found


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_layer_imports_only_downward(layer):
    bad = {k: v for k, v in _imported_layers(layer).items() if k in FORBIDDEN[layer]}
    assert not bad, f"planner.{layer} imports {bad}"

