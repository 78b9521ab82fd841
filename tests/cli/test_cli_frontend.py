"""The command line as a user meets it: exit codes, output, error messages."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path


from planner.cli import main
from tests.conftest import instance

BLOCKS_PLAN = "(pick-up b)\n(stack b a)\n(pick-up c)\n(stack c b)\n(pick-up d)\n(stack d c)\n"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_ground_prints_counts_and_json(capsys):
    d, p = instance("blocks", 1)
    code, out, _ = run(capsys, "ground", str(d), str(p))
    assert code == 0
    assert "objects  4" in out and "actions  40" in out
    code, out, _ = run(capsys, "ground", str(d), str(p), "--json", "--list")
    data = json.loads(out)
    assert data["objects"] == 4 and data["actions"] == 40 and data["fluents"] == 0
    assert "(pick-up a)" in data["grounded_actions"]


def test_ground_list_prints_every_action(capsys):
    d, p = instance("gripper", 1)
    code, out, _ = run(capsys, "ground", str(d), str(p), "--list")
    assert code == 0
    assert "(move rooma roomb)" in out


def test_typo_in_domain_points_at_line_and_column(capsys, tmp_path: Path):
    d, p = instance("blocks", 1)
    text = d.read_text().replace("(clear ?x) (ontable ?x)", "(claer ?x) (ontable ?x)")
    bad = tmp_path / "domain.pddl"
    bad.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "claer" in l)
    col = text.splitlines()[line - 1].index("claer") + 1
    code, out, err = run(capsys, "ground", str(bad), str(p))
    assert code == 2 and out == ""
    assert err.startswith(f"{bad}:{line}:{col}: undefined predicate 'claer'")
    assert "did you mean 'clear'" in err
    assert "^^^^^" in err and "Traceback" not in err


def test_missing_file_is_bad_input(capsys, tmp_path: Path):
    d, _ = instance("blocks", 1)
    code, _, err = run(capsys, "ground", str(d), str(tmp_path / "nope.pddl"))
    assert code == 2 and "nope.pddl" in err


def test_validate_exit_codes(capsys, tmp_path: Path):
    d, p = instance("blocks", 1)
    good = tmp_path / "good.plan"
    good.write_text(BLOCKS_PLAN)
    code, out, _ = run(capsys, "validate", str(d), str(p), str(good))
    assert code == 0 and out.startswith("VALID")
    bad = tmp_path / "bad.plan"
    bad.write_text("\n".join(BLOCKS_PLAN.splitlines()[:-1]) + "\n")
    code, out, _ = run(capsys, "validate", str(d), str(p), str(bad))
    assert code == 1 and out.startswith("INVALID") and "(on d c)" in out
    code, out, _ = run(capsys, "validate", str(d), str(p), str(bad), "--json")
    data = json.loads(out)
    assert data["valid"] is False and data["reason"].lower() == "goal"
    broken = tmp_path / "broken.plan"
    broken.write_text("(pick-up b)\n(stack b a\n")
    code, _, err = run(capsys, "validate", str(d), str(p), str(broken))
    assert code == 2 and f"{broken}:2:" in err


def test_explain_traces_each_step(capsys, tmp_path: Path):
    d, p = instance("blocks", 1)
    plan = tmp_path / "p.plan"
    plan.write_text("(pick-up b)\n(stack b c)\n")
    code, out, _ = run(capsys, "explain", str(d), str(p), str(plan))
    assert code == 1
    assert "(pick-up b)" in out and "(holding b)" in out
    assert "(on b c)" in out


def test_python_dash_m_entry_point_reports_errors_without_traceback(tmp_path: Path):
    bad = tmp_path / "d.pddl"
    bad.write_text("(define (domain d)\n  (:predicates (p))\n  (:action a :parameters ()\n"
                   "   :precondition (p) :effect (q)))\n")
    proc = subprocess.run([sys.executable, "-m", "planner", "ground", str(bad), str(bad)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert f"{bad}:4:" in proc.stderr and "undefined predicate 'q'" in proc.stderr
    assert "Traceback" not in proc.stderr
