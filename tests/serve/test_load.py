"""A classroom at once: 30 solves sent together to a server of two solve
workers, each answered (its place in the queue, then a plan VAL accepts),
none lost; every worker runs under its address-space limit.  Bounded in
time: each wait has a timeout, so a lost answer fails the test."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from tests.conftest import ROOT, run_val_many
from tests.serve.conftest import STARTED, request, solve_events

DOMAIN = ROOT / "domains" / "blocksworld.pddl"
PROBLEM = ROOT / "problems" / "blocksworld" / "p01.pddl"
STUDENTS = 30


def test_thirty_concurrent_solves_are_all_answered_with_valid_plans(server):
    texts = {"domain": DOMAIN.read_text(), "problem": PROBLEM.read_text()}

    def student(k: int) -> list[dict]:
        status, job = request(server, "/api/solve", {**texts, "time_limit": 1, "seed": k})
        assert status == 200, job
        return [{"type": "accepted", "position": job["position"]}] + \
            solve_events(server, job["id"], timeout=180)

    with ThreadPoolExecutor(STUDENTS) as pool:
        runs = list(pool.map(student, range(STUDENTS), timeout=300))
    assert len(runs) == STUDENTS
    positions = [r[0]["position"] for r in runs]
    assert max(positions) > 2           # more students than workers: some waited
    plans = []
    for events in runs:
        kinds = [e["type"] for e in events]
        assert kinds[1] == "queued" and "started" in kinds and kinds[-1] == "done", kinds
        # a waiting student sees the place move up, never down
        places = [e["position"] for e in events if e["type"] == "queued"]
        assert places == sorted(places, reverse=True)
        result = events[-1]["result"]
        assert result["solved"], result
        plans.append(result["plan"])
    assert all(v.valid for v in run_val_many(DOMAIN, PROBLEM, plans))


def _children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        out += [int(c) for c in text]
    return out


def test_every_worker_runs_under_an_address_space_limit(server):
    assert request(server, "/api/status")[1]["ready"]
    limited = []
    for pid in _children(STARTED["pid"]):    # the workers and multiprocessing's tracker
        limits = Path(f"/proc/{pid}/limits").read_text()
        line = next(ln for ln in limits.splitlines() if ln.startswith("Max address space"))
        limited.append(line.split()[3] != "unlimited")
    assert sum(limited) >= 3           # two solve workers and one for the quick buttons
