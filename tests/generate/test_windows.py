"""Underwater missions with time windows (``planner generate ... --windows``):
the windows are timed initial literals the witness respects, the planner
solves a small windowed mission inside its windows, and the shipped case
study variant is solvable as shipped."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from planner import api
from planner.experiments.cli import main
from planner.ga import GAConfig
from planner.generate import mission_pddl, mission_windows, random_mission, witness_plan
from planner.plans.planfile import format_plan, parse_plan

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = ROOT / "domains" / "underwater-windows.pddl"
PLAIN = ROOT / "domains" / "underwater.pddl"
VARIANT = ROOT / "problems" / "underwater" / "case-study-windows.pddl"


def _inside(plan_text: str, windows: dict[str, tuple[tuple[int, int], ...]]) -> list[str]:
    """The window-needing steps of a plan that do NOT lie inside a window of
    their fact (an empty list: all inside)."""
    out = []
    for start, duration, words in ((s.start, s.duration, (s.name,) + s.args)
                                   for s in parse_plan(plan_text).steps):
        if words[0] == "comm-send-data":
            fact = f"(comm-window {words[1]})"
        elif words[0] == "scan-area":
            fact = f"(area-open {words[2]})"
        else:
            continue
        if not any(lo <= start and start + duration <= hi for lo, hi in windows.get(fact, ())):
            out.append(f"{start}: {' '.join(words)} outside {windows.get(fact)}")
    return out


@pytest.mark.parametrize("seed", [0, 3])
def test_windowed_witness_is_valid_for_val_and_our_validator(tmp_path, val, seed):
    mission = random_mission(3, 6, rng=np.random.default_rng(seed), seed=seed)
    path = tmp_path / "w.pddl"
    path.write_text(mission_pddl(mission, windows=True))
    text = path.read_text()
    assert "(:domain underwater-windows)" in text
    assert re.search(r"\(at \d+ \(not \(comm-window auv\d\)\)\)", text)  # TILs close windows
    plan = witness_plan(mission)
    verdict = val(DOMAIN, path, plan)
    assert verdict.valid, verdict.output[-800:]
    assert api.load(DOMAIN, path).validate(parse_plan(plan)).valid
    assert _inside(plan, mission_windows(mission)) == []
    # the windows bind: a transfer moved out of its window is refused by VAL
    windows = mission_windows(mission)
    fact, spans = next((f, s) for f, s in windows.items() if f.startswith("(comm"))
    auv = fact.strip("()").split()[1]
    lines = plan.splitlines()
    k = next(i for i, line in enumerate(lines) if f"(comm-send-data {auv} " in line)
    start, rest = lines[k].split(":", 1)
    lines[k] = f"{spans[-1][1] + 1:.3f}:{rest}"  # after the last window closes
    assert not val(DOMAIN, path, "\n".join(lines) + "\n").valid


def test_windows_leave_the_plain_mission_unchanged():
    mission = random_mission(2, 4, rng=np.random.default_rng(5))
    plain = mission_pddl(mission)
    assert "(:domain underwater)" in plain and "comm-window" not in plain
    assert plain == mission_pddl(random_mission(2, 4, rng=np.random.default_rng(5)))


def test_planner_solves_a_small_windowed_mission_inside_its_windows(tmp_path, val):
    mission = random_mission(2, 4, rng=np.random.default_rng(0), seed=0)
    path = tmp_path / "w.pddl"
    path.write_text(mission_pddl(mission, windows=True))
    loaded = api.load(DOMAIN, path)
    out = api.solve(loaded, GAConfig(population=30, generations=200), seed=0)
    assert out.solved
    plan_text = format_plan(out.plan)
    verdict = val(DOMAIN, path, plan_text)
    assert verdict.valid, verdict.output[-800:]
    assert _inside(plan_text, mission_windows(mission)) == []


def test_shipped_variant_parses_and_its_plan_is_valid(val):
    plan = (VARIANT.with_suffix(".plan")).read_text()
    loaded = api.load(DOMAIN, VARIANT)
    assert loaded.task.timed is not None and len(loaded.task.timed) > 0
    assert loaded.validate(parse_plan(plan)).valid
    verdict = val(DOMAIN, VARIANT, plan)
    assert verdict.valid, verdict.output[-800:]


def test_cli_windows_and_refusal(tmp_path, capsys):
    out, witness = tmp_path / "m.pddl", tmp_path / "m.plan"
    args = ["generate", "underwater", "--agents", "2", "--tasks", "3", "--seed", "4"]
    assert main(args + ["--windows", "-o", str(out), "--witness", str(witness)]) == 0
    assert "--windows" in out.read_text()
    assert api.load(DOMAIN, out).validate(parse_plan(witness.read_text())).valid
    # measurements only: nothing to send, no area, so no window to place
    bad = tmp_path / "bad.pddl"
    assert main(["generate", "underwater", "--agents", "2", "--tasks", "2", "--sites", "3",
                 "--kinds", "measure", "--windows", "-o", str(bad)]) == 2
    assert "--windows needs data to send or an area to survey" in capsys.readouterr().err
    assert not bad.exists()
