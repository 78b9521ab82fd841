"""The underwater mission generator: deterministic, parseable, solvable, and
large missions ground within the limits."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from planner import api
from planner.experiments.cli import main
from planner.fileio import write_text_atomic as write_atomic
from planner.generate import CASE_STUDY_KINDS, mission_pddl, random_mission, witness_plan
from planner.plans.planfile import parse_plan

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = ROOT / "domains" / "underwater.pddl"


def _write(tmp_path: Path, agents: int, tasks: int, seed: int, **kw) -> tuple[Path, object]:
    mission = random_mission(agents, tasks, rng=np.random.default_rng(seed), seed=seed, **kw)
    path = tmp_path / f"m{agents}x{tasks}-{seed}.pddl"
    path.write_text(mission_pddl(mission))
    return path, mission


def test_same_seed_same_mission_other_seed_other_mission():
    text = [mission_pddl(random_mission(4, 8, rng=np.random.default_rng(s))) for s in (7, 7, 8)]
    assert text[0] == text[1]
    assert text[0] != text[2]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_witness_plan_solves_the_mission_for_val_and_our_validator(tmp_path, val, seed):
    path, mission = _write(tmp_path, 3, 7, seed)
    plan_text = witness_plan(mission)
    verdict = val(DOMAIN, path, plan_text)
    assert verdict.valid, verdict.output[-800:]
    loaded = api.load(DOMAIN, path)
    assert loaded.validate(parse_plan(plan_text)).valid
    # the goals are those of the case study's kind: main tasks, data, reports, home
    goal = mission_pddl(mission).split("(:goal", 1)[1]
    for v in mission.vehicles:
        assert f"(status-reported {v.name})" in goal and f"(at {v.name} base)" in goal


def test_vehicles_are_heterogeneous_and_batteries_cover_their_share():
    mission = random_mission(6, 12, rng=np.random.default_rng(3))
    for attr in ("velocity", "energy_rate", "battery"):
        assert len({getattr(v, attr) for v in mission.vehicles}) > 1
    assert all(v.battery > 0 for v in mission.vehicles)


def test_case_study_kinds_only_scan_and_image():
    mission = random_mission(5, 20, rng=np.random.default_rng(4), kinds=CASE_STUDY_KINDS)
    assert {t.kind for t in mission.tasks} <= set(CASE_STUDY_KINDS)


@pytest.mark.parametrize("agents,tasks", [(10, 30), (20, 60)])
def test_large_missions_ground_within_the_limits(tmp_path, agents, tasks):
    path, mission = _write(tmp_path, agents, tasks, 11)
    t0 = time.perf_counter()
    loaded = api.load(DOMAIN, path)  # default GroundingLimits
    seconds = time.perf_counter() - t0
    task = loaded.task
    print(f"{agents}x{tasks}: {len(mission.sites) - 1} sites, {task.num_actions} actions, "
          f"{task.num_facts} facts, {task.num_fluents} fluents, ground {seconds:.1f} s")
    schemas = {a.name for a in task.actions}
    assert {"goto-below-surface", "comm-send-data", "comm-status-report"} <= schemas
    # the witness is a valid plan of the grounded task, so nothing needed was pruned
    assert loaded.validate(parse_plan(witness_plan(mission))).valid


def test_cli_writes_the_file_atomically_and_is_deterministic(tmp_path, capsys):
    out, witness = tmp_path / "m.pddl", tmp_path / "m.plan"
    args = ["generate", "underwater", "--agents", "3", "--tasks", "5", "--seed", "9"]
    assert main(args + ["-o", str(out), "--witness", str(witness)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.pddl", "m.plan"]  # no temp left
    first = out.read_text()
    assert "--seed 9" in first
    assert main(args) == 0  # to stdout
    assert capsys.readouterr().out == first
    loaded = api.load(DOMAIN, out)
    assert loaded.validate(parse_plan(witness.read_text())).valid


def test_cli_bad_counts_exit_2(capsys):
    with pytest.raises(SystemExit) as exit_:   # argparse refuses it, with the range
        main(["generate", "underwater", "--agents", "0", "--tasks", "5"])
    assert exit_.value.code == 2
    assert "--agents: 0 is out of range: expected a whole number from 1 to 100" in \
        capsys.readouterr().err
    assert main(["generate", "underwater", "--agents", "2", "--tasks", "5",
                 "--kinds", "scan-area,dance"]) == 2


def test_write_atomic_replaces_whole_file(tmp_path):
    path = tmp_path / "f.txt"
    write_atomic(path, "old")
    write_atomic(path, "new text")
    assert path.read_text() == "new text"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]
    assert path.stat().st_mode & 0o777 == 0o644  # not mkstemp's private 0600
