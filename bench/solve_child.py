"""The child process of bench/measure.py: ``planner solve`` as the command
line runs it, with :func:`planner.api.solve` wrapped to note the first valid
plan of the GA's progress callback.

    python bench/solve_child.py REPORT.json solve DOMAIN PROBLEM --json ...

Writes REPORT.json (atomically): the exit status, the ``--json`` output,
the first valid plan (generation, search seconds, child wall and CPU time)
and the wall time at which ``api.solve`` was called and returned; the
partial record (``"partial": true``) as soon as each of these is known.
"""
import time

T0 = time.monotonic()

import contextlib  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402

report_path, argv = sys.argv[1], sys.argv[2:]
rec = {"first": None, "final_search_seconds": None}
import planner.api as api  # noqa: E402

_solve = api.solve


def _dump(**more):
    """Write what is known so far (atomically): a run killed at its deadline
    still tells when its search started and when it found its first plan."""
    tmp = report_path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump({**rec, **more}, fh)
    os.replace(tmp, report_path)


def _valid_so_far(stats):
    m = getattr(stats, "best_makespan", float("nan"))
    return bool(getattr(stats, "best_feasible", False)) or (m == m and not math.isinf(m))


def solve(*args, callback=None, **kw):
    cpu0 = time.process_time()
    rec["solve_called_wall"] = time.monotonic() - T0
    _dump(partial=True)

    def cb(gen, stats):
        if rec["first"] is None and _valid_so_far(stats):
            rec["first"] = {"generation": int(gen), "seconds": float(stats.seconds),
                            "wall": time.monotonic() - T0,
                            "cpu": time.process_time() - cpu0}
            _dump(partial=True)
        if callback is not None:
            callback(gen, stats)
    out = _solve(*args, callback=cb, **kw)
    rec["final_search_seconds"] = float(out.evolution.seconds)
    if rec["first"] is None:
        for h in out.evolution.history:
            if _valid_so_far(h):
                rec["first"] = {"generation": int(h.generation), "seconds": float(h.seconds),
                                "wall": None, "cpu": None}
                break
    rec["solve_returned_wall"] = time.monotonic() - T0
    _dump(partial=True)
    return out


api.solve = solve
from planner.cli import main, process_start  # noqa: E402

buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    # the limit's clock starts with this process, as for ``planner solve``
    # (not at this call, after the imports: seconds on a loaded machine)
    code = main(argv, started=process_start())
text = buf.getvalue()
try:
    data = json.loads(text)
except ValueError:
    data = None
report = {"exit": code, "json": data, "stdout_head": text[:300] if data is None else "",
          "wall": time.monotonic() - T0, **rec}
_dump(**report, partial=False)
sys.stdout.flush()
os._exit(code)   # skip interpreter teardown: it is not part of the run
