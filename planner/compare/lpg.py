"""LPG-td run as its own program on the original files, with a seed.

unified-planning's wrapper of LPG-td (up-lpg) refuses what LPG-td itself
plans for, among them ``(:metric minimize (total-time))`` and negative
conditions (every IPC 2002 satellite-time file: "problem kind: makespan,
negative_conditions"), so ``planner compare`` and ``planner benchmark`` call
the ``lpg`` binary that up-lpg ships as ``bench/bench_ipc.py`` does:
``lpg -o D -f P -n 1 -out PLAN -cputime L -seed S`` in a folder of its own
(its first plan: first = final = its time).  LPG-td separates dependent
happenings by 0.00025 s (up-lpg's engine epsilon), and at VAL's default
0.01 every temporal plan of it fails, so its plans are checked at that
separation (:data:`TOLERANCE`; the report's ``tolerance``), by our
validator and by VAL alike.  Runs in the child of
:func:`planner.compare.runners.run_planner`, which reports what :func:`run` gives.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from planner.plans.plan import Plan
from planner.plans.planfile import parse_plan

#: LPG-td's separation of dependent happenings (seconds), the tolerance its plans are checked at
TOLERANCE = 0.00025
#: a step of LPG-td's plan file: ``t: (ACT ARGS) [d])``, a stray parenthesis at the end
#: (bench/bench_ipc.py's reading, kept: whatever follows d inside the brackets is skipped;
#: every plan read is validated after)
_STEP = re.compile(r"^\s*([\d.]+)\s*:\s*\(([^()]*)\)\s*(?:\[\s*([\d.]+)[^\]]*\])?")


def find_lpg() -> str | None:
    """The LPG-td binary of the up-lpg package, else ``lpg`` on the PATH."""
    spec = importlib.util.find_spec("up_lpg")
    if spec is not None and spec.origin:
        cand = Path(spec.origin).parent / "lpg"
        if cand.is_file():
            return str(cand)
    return shutil.which("lpg")


def plan_text(sol: str, durative: bool) -> str:
    """An LPG-td ``.SOL`` file as an IPC plan our reader and VAL take: LPG-td
    writes ``t: (ACT ARGS) [d])`` and numbers the steps of a plan without
    durations by parallel layer, which becomes a sequence here (stable)."""
    steps = []
    for i, raw in enumerate(sol.splitlines()):
        m = _STEP.match(raw.split(";", 1)[0])
        if m:
            steps.append((float(m.group(1)), i, m.group(2).strip().lower(), m.group(3)))
    if durative:
        return "".join(f"{t:.4f}: ({a}) [{d}]\n" for t, _, a, d in steps)
    return "".join(f"({a})\n" for _, _, a, _ in sorted(steps))


@dataclass(frozen=True)
class LpgRun:
    """What one LPG-td run gave: ``status`` a value of
    :class:`planner.compare.runners.RunStatus`; ``tolerance`` the separation
    its plan is to be checked at (temporal plans), else None."""

    status: str
    seconds: float | None = None
    plan: Plan | None = None
    reason: str = ""
    tolerance: float | None = None


def run(domain: str, problem: str, time_limit: float, seed: int) -> LpgRun:
    """One LPG-td run on the files, ``-cputime`` and a wall of ``time_limit``.
    Whether it plans for the files is its own word: up-lpg's account of what
    it supports refuses satellite-time and satellite-numeric, which it plans
    for; on what it cannot read (ADL: schedule) it exits 1, an error row."""
    exe = find_lpg()
    if exe is None:
        return LpgRun("not installed", reason="no LPG-td binary (up-lpg)")
    # its plan files land beside -out and in its cwd: a folder of its own, absolute paths
    domain_path, problem_path = Path(domain).resolve(), Path(problem).resolve()
    with tempfile.TemporaryDirectory(prefix="planner-lpg-") as tmp:
        cmd = [exe, "-o", str(domain_path), "-f", str(problem_path), "-n", "1",
               "-out", str(Path(tmp) / "plan"), "-cputime", f"{max(1.0, time_limit):g}",
               "-seed", str(int(seed))]
        t0 = time.monotonic()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, cwd=tmp, start_new_session=True)
        try:
            out, _ = proc.communicate(timeout=time_limit)
            killed = False
        except subprocess.TimeoutExpired:   # -cputime counts CPU, the limit wall time
            os.killpg(proc.pid, signal.SIGKILL)
            out, _ = proc.communicate()
            killed = True
        seconds = time.monotonic() - t0
        sols = sorted(Path(tmp).glob("plan*.SOL"))
        sol = sols[-1].read_text(errors="replace") if sols else ""
    if not sol:
        tail = " | ".join([ln.strip() for ln in out.splitlines() if ln.strip()][-3:])
        if killed:
            return LpgRun("timeout", float(time_limit), reason=f"no plan within {time_limit:g} s")
        if proc.returncode != 0:   # e.g. a feature it does not read (ADL): no word of it
            return LpgRun("error", seconds,
                          reason=f"LPG-td exited with code {proc.returncode}: {tail}"[:300])
        return LpgRun("unsolved", seconds, reason=f"no plan: {tail}"[:300])
    durative = ":durative-action" in domain_path.read_text(errors="replace").lower()
    plan = parse_plan(plan_text(sol, durative), source="LPG-td's plan")
    return LpgRun("solved", seconds, plan, tolerance=TOLERANCE if durative else None)
