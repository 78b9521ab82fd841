"""One ``planner solve`` in a child process, measured: the shared part of
``bench_scale.py`` and ``bench_ipc.py``.

The child runs the command line a user runs (``planner.cli.main`` with
``solve DOMAIN PROBLEM --json --time-limit L --seed S -o PLAN``), in a fresh
interpreter, so the figures are those of whatever code the worktree holds.
Around it the child wraps :func:`planner.api.solve` to see the GA's progress
callback: the first :class:`~planner.ga.search.algorithm.GenerationStats` whose
``best_makespan`` is finite or ``best_feasible`` is true is the first valid
plan (its ``seconds`` are the search's own clock, from the start of
``evolve``; the wrapper also notes the wall time since the child started).
When the ``--json`` output carries ``first_plan_seconds`` (the anytime
search adds it) that figure wins and ``first_plan_source`` says ``json``;
else it is ``history``, or ``final`` when only the final polish made the
plan valid (the search's whole time is then the first-plan time).

The parent measures what the child cannot: wall time from spawn to exit,
CPU time (user + system) and peak RSS from ``os.wait4``, and kills the
child's process group ``grace`` seconds after the time limit.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent

#: the child: bench/solve_child.py (a file, so that ``ps`` shows a short command)
CHILD = Path(__file__).resolve().parent / "solve_child.py"


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def run_solve(domain: str | os.PathLike[str], problem: str | os.PathLike[str], *,
              time_limit: float, seed: int = 0, plan_path: str | os.PathLike[str] | None = None,
              extra: list[str] | None = None, grace: float = 60.0) -> dict[str, Any]:
    """Solve one problem in a child process and measure it.

    Returns a dict: ``status`` (solved / unsolved / bad input / error /
    killed), ``exit``, ``wall_s`` (spawn to exit, as the parent sees it),
    ``cpu_s`` (user + system of the child), ``rss_mb`` (its peak resident
    set), ``first_plan_s`` and ``first_plan_source`` (see the module
    docstring), ``first_plan_wall_s`` (since the child started; None when
    only the history told), ``first_plan_cpu_s`` (CPU time of the child
    from the call of ``api.solve`` to the first plan: the figure a loaded
    machine disturbs least), ``start_s`` (wall time from the child's start
    to the call of ``api.solve``: imports, parsing, grounding), ``solve_end_s``
    (to its return: the search, polishing, scheduling and validation;
    ``wall_s`` minus this is the output and the exit), ``makespan``, ``metric``, ``generations``,
    ``stop_reason``, ``search_s`` and ``note``.  The plan, when solved, is
    in ``plan_path``.
    """
    with tempfile.TemporaryDirectory(prefix="bench-solve-") as tmp:
        report = Path(tmp) / "report.json"
        plan = Path(plan_path) if plan_path is not None else Path(tmp) / "plan.txt"
        if plan.exists():
            plan.unlink()
        argv = ["solve", str(domain), str(problem), "--json", "--quiet",
                "--time-limit", repr(float(time_limit)), "--seed", str(int(seed)),
                "-o", str(plan), *(extra or [])]
        env = dict(os.environ)
        env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"]
                                         if env.get("PYTHONPATH") else "")
        err_path = Path(tmp) / "stderr.txt"
        t0 = time.monotonic()
        with open(err_path, "w") as err:
            proc = subprocess.Popen([sys.executable, str(CHILD), str(report), *argv],
                                    stdout=subprocess.DEVNULL, stderr=err, env=env,
                                    start_new_session=True)
            killed = False
            deadline = t0 + time_limit + grace
            while True:
                pid, status, ru = os.wait4(proc.pid, os.WNOHANG)
                if pid:
                    break
                if time.monotonic() > deadline:
                    killed = True
                    try:
                        os.killpg(proc.pid, signal.SIGKILL)
                    except ProcessLookupError:
                        pass
                    pid, status, ru = os.wait4(proc.pid, 0)
                    break
                time.sleep(0.02)
            proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.monotonic() - t0
        out: dict[str, Any] = {
            "exit": proc.returncode, "wall_s": round(wall, 3),
            "cpu_s": round(ru.ru_utime + ru.ru_stime, 3),
            "rss_mb": round(ru.ru_maxrss / 1024, 1),  # Linux: kilobytes
            "first_plan_s": None, "first_plan_source": None, "first_plan_wall_s": None,
            "first_plan_cpu_s": None, "start_s": None, "solve_end_s": None,
            "makespan": None, "metric": None, "generations": None, "stop_reason": None,
            "search_s": None, "note": ""}
        stderr = [ln for ln in err_path.read_text(errors="replace").splitlines()
                  if ln.strip() and ": warning: " not in ln]
        rep = json.loads(report.read_text()) if report.is_file() else {}
        if killed:
            out.update(status="killed", note=f"killed at {wall:.0f} s "
                                             f"(time limit {time_limit:g} s + {grace:g} s)")
            _timings(out, rep)
            return out
        if rep.get("partial", True) and proc.returncode in (0, 1) and rep:
            # the time-limit wall answered and ended the child (planner/cli/wall.py):
            # the plan it names is on disk when the exit is 0
            solved = proc.returncode == 0 and plan.is_file()
            out.update(status="solved" if solved else "unsolved",
                       note="answered by the time-limit wall")
            if solved:
                from planner.compare.rows import plan_makespan
                from planner.plans.planfile import read_plan
                out["makespan"] = plan_makespan(read_plan(plan))
            _timings(out, rep)
            return out
        if not rep and proc.returncode == 1 and not any("Traceback" in ln for ln in stderr):
            # the wall came before the search started (the clock runs from the
            # child's start: its imports count): no plan, exit 1
            out.update(status="unsolved", note="answered by the time-limit wall before the search")
            return out
        if rep.get("partial", True):
            out.update(status="error", note=" | ".join(stderr[-3:])[:300])
            return out
    data = rep.get("json") or {}
    code = rep["exit"]
    out["status"] = {0: "solved", 1: "unsolved", 2: "bad input"}.get(code, "error")
    if not data:
        out["note"] = (" | ".join(stderr[-2:]) or rep.get("stdout_head", ""))[:300]
        return out
    out.update(makespan=data.get("makespan"), metric=data.get("metric"),
               generations=data.get("generations"), stop_reason=data.get("stop_reason"),
               search_s=data.get("search_seconds", data.get("seconds")))
    if _finite(data.get("first_plan_seconds")):
        out.update(first_plan_s=data["first_plan_seconds"], first_plan_source="json")
    elif out["status"] == "solved" and not rep.get("first") \
            and _finite(rep.get("final_search_seconds")):
        out.update(first_plan_s=round(rep["final_search_seconds"], 3),
                   first_plan_source="final")
    _timings(out, rep)
    if out["status"] != "solved":
        faults = data.get("faults") or []
        out["note"] = (faults[0] if faults else data.get("reason", ""))[:200]
    return out


def _timings(out: dict[str, Any], rep: dict[str, Any]) -> None:
    """The child's own clocks (also those of a killed child's partial report)."""
    first = rep.get("first") or {}
    if out["first_plan_s"] is None and _finite(first.get("seconds")):
        out.update(first_plan_s=round(first["seconds"], 3), first_plan_source="history")
    if _finite(first.get("wall")):
        out["first_plan_wall_s"] = round(first["wall"], 3)
    if _finite(first.get("cpu")):
        out["first_plan_cpu_s"] = round(first["cpu"], 3)
    if _finite(rep.get("solve_called_wall")):
        out["start_s"] = round(rep["solve_called_wall"], 3)
    if _finite(rep.get("solve_returned_wall")):
        out["solve_end_s"] = round(rep["solve_returned_wall"], 3)


def val_check(domain: str | os.PathLike[str], problem: str | os.PathLike[str],
              plan_text: str, tolerance: float | None = None) -> str:
    """VAL's verdict on a plan: ``valid``, ``INVALID`` or ``absent`` (not installed)."""
    from planner.compare.val import run_val

    verdict = run_val(domain, problem, plan_text, timeout=300.0, tolerance=tolerance)
    if verdict is None:
        return "absent"
    return "valid" if verdict.valid else "INVALID"


def warm_up(domain: str | os.PathLike[str], problem: str | os.PathLike[str],
            time_limit: float = 5.0) -> dict[str, Any]:
    """One discarded solve, so that no measured run pays numba's one-time compilation."""
    return run_solve(domain, problem, time_limit=time_limit, grace=600.0)


def median(values: list[float | None], *, keep_inf: bool = False) -> float | None:
    """The median of the finite values (and of +inf too with ``keep_inf``:
    an unsolved run counts as infinitely slow); None when there are none."""
    vals = sorted(v for v in values
                  if _finite(v) or (keep_inf and isinstance(v, float) and v == math.inf))
    if not vals:
        return None
    mid = len(vals) // 2
    return vals[mid] if len(vals) % 2 else (vals[mid - 1] + vals[mid]) / 2


def parse_range(text: str) -> list[int]:
    """``1-5,8`` -> [1, 2, 3, 4, 5, 8]."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return list(dict.fromkeys(out))


def fmt(x: Any, digits: int = 2) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.{digits}f}"
    return str(x)


def write_json(path: str | os.PathLike[str], data: Any) -> None:
    """Write atomically (temp file + rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)
