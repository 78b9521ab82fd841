"""PDDL 1.2 ``:vars`` (IPC 1998's mystery, issue 28): planned as parameters
after the declared ones, end to end on the real files.  VAL refuses
``:vars``, so VAL checks the plans against the same domain with each
action's ``:vars`` moved into its ``:parameters`` (the compilation the
planner makes)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from planner.cli import main
from tests.conftest import ipc_extra, run_val

VARIANT = "ipc-1998/mystery-round-1-adl"


def compiled(domain_text: str) -> str:
    """The domain with ``:parameters (P) :vars (V)`` written ``:parameters (P V)``,
    and without the ``(in-package ...)`` form VAL refuses too."""
    text = re.sub(r'\(in-package\s+"[^"]*"\)', "", domain_text, flags=re.IGNORECASE)
    return re.sub(r":parameters\s*\(([^()]*)\)\s*:vars\s*\(([^()]*)\)",
                  r":parameters (\1 \2)", text, flags=re.IGNORECASE)


@pytest.mark.parametrize("n", [1, 2])
def test_mystery_is_solved_and_val_accepts_the_compiled_plan(n, capsys, tmp_path: Path):
    d, p = ipc_extra(VARIANT, n)
    out = tmp_path / "plan"
    assert main(["solve", str(d), str(p), "--generations", "60", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "its :vars (?n ?s1 ?s2) are planned as parameters" in err
    text = out.read_text()
    steps = re.findall(r"^\((\S+)((?: \S+)*)\)", text, flags=re.MULTILINE)
    assert steps
    arity = {"overcome": 5, "succumb": 5, "feast": 5}
    assert all(len(args.split()) == arity[name] for name, args in steps), text
    dom = tmp_path / "compiled-domain.pddl"
    dom.write_text(compiled(d.read_text()))
    verdict = run_val(dom, p, text)
    assert verdict.valid, verdict.output


def test_a_step_without_its_vars_is_refused_naming_them(capsys, tmp_path: Path):
    d, p = ipc_extra(VARIANT, 1)
    plan = tmp_path / "short.plan"
    plan.write_text("(overcome abrasion rest)\n")
    assert main(["validate", str(d), str(p), str(plan)]) == 1
    out = capsys.readouterr().out
    assert "action 'overcome' takes 5 arguments" in out
    assert "the step gives 2; its last 3 are its PDDL 1.2 :vars, which a step names too" in out
