"""The playground's targets (issue 27), measured against a real server.

Starts ``planner serve`` on a free port (``--workers``, default 2), waits
for its workers, then measures:

1. Check, Ground and Explain on every shipped example (the examples menu),
   as a page sends them, ``--repeat`` times each: the median and the slowest;
2. the Sussman anomaly's Solve: seconds from the request to the first plan
   on the event stream (the worker warm);
3. ``--students`` solves of the case study sent at once with
   ``--time-limit``: each answered (a queue place, then a plan the
   project's validator accepted), none lost, and the peak resident memory
   of the server and its workers together, sampled every 0.2 s.

Usage: ``python bench/bench_serve.py [--students 30] [--time-limit 5]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def post(base: str, path: str, body: dict, timeout: float = 600) -> tuple[int, dict]:
    req = urllib.request.Request(base + path, data=json.dumps(body).encode(),
                                 headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as resp:
            return resp.status, json.loads(resp.read())
    except urllib.error.HTTPError as err:
        return err.code, json.loads(err.read())


def get(base: str, path: str) -> object:
    with urllib.request.urlopen(base + path, timeout=60) as resp:
        return json.loads(resp.read())


def events(base: str, job: str, first_plan: list | None = None, t0: float = 0.0):
    out = []
    with urllib.request.urlopen(f"{base}/api/solve/{job}/events", timeout=900) as resp:
        for line in resp:
            line = line.decode().strip()
            if line.startswith("data:"):
                out.append(json.loads(line[5:]))
                if first_plan is not None and out[-1]["type"] == "plan" and not first_plan:
                    first_plan.append(time.monotonic() - t0)
    return out


def rss_mb(pid: int) -> float:
    """Resident memory of ``pid`` and its children, MB."""
    pids = [pid]
    for task in Path(f"/proc/{pid}/task").iterdir():
        pids += [int(c) for c in (task / "children").read_text().split()]
    total = 0
    for p in pids:
        try:
            for line in Path(f"/proc/{p}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    total += int(line.split()[1])
        except OSError:
            pass
    return total / 1024


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--students", type=int, default=30)
    ap.add_argument("--time-limit", type=float, default=5.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    proc = subprocess.Popen([sys.executable, "-m", "planner", "serve", "--port", "0",
                             "--workers", str(args.workers), "--max-queue", "200"],
                            cwd=ROOT, stdout=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        base = proc.stdout.readline().split()[3].rstrip("/")
        while not get(base, "/api/status")["ready"]:
            time.sleep(0.3)
        print(f"server {base}, {args.workers} solve workers, load average "
              f"{os.getloadavg()[0]:.2f}")
        times: dict[str, list[float]] = {"check": [], "ground": [], "explain": []}
        for entry in get(base, "/api/examples"):
            ex = get(base, f"/api/examples/{entry['key']}")
            if not ex["problem"]:
                continue
            for kind in ("check", "ground") + (("explain",) if ex["plan"] else ()):
                for _ in range(args.repeat):
                    t = time.monotonic()
                    status, _ = post(base, f"/api/{kind}", ex)
                    assert status == 200, (kind, entry["key"])
                    times[kind].append(time.monotonic() - t)
        print("over every shipped example, median / slowest: " +
              ", ".join(f"{k} {statistics.median(v):.3f} / {max(v):.3f} s"
                        for k, v in times.items()))
        sussman = get(base, "/api/examples/blocksworld/p01")
        firsts = []
        for _ in range(args.repeat):
            t0, first = time.monotonic(), []
            _, job = post(base, "/api/solve", {**sussman, "time_limit": 2})
            events(base, job["id"], first, t0)
            firsts.append(first[0])
        print(f"Sussman anomaly, request to first plan: median {statistics.median(firsts):.3f} s,"
              f" max {max(firsts):.3f} s ({args.repeat} solves)")
        case = get(base, "/api/examples/underwater/case-study")
        peak, stop = [rss_mb(proc.pid)], threading.Event()

        def sample() -> None:
            while not stop.wait(0.2):
                peak.append(rss_mb(proc.pid))
        threading.Thread(target=sample, daemon=True).start()
        t0 = time.monotonic()

        def student(k: int):
            status, job = post(base, "/api/solve", {**case, "time_limit": args.time_limit,
                                                    "seed": k})
            return status, job, events(base, job["id"]) if status == 200 else []
        with ThreadPoolExecutor(args.students) as pool:
            runs = list(pool.map(student, range(args.students)))
        wall = time.monotonic() - t0
        stop.set()
        queued = [job.get("position", 0) for _, job, _ in runs]
        valid = sum(1 for _, _, ev in runs if ev and ev[-1]["type"] == "done"
                    and ev[-1]["result"]["solved"])
        for _, _, ev in runs:
            if ev and not (ev[-1]["type"] == "done" and ev[-1]["result"]["solved"]):
                last = ev[-1].get("result") or ev[-1].get("error")
                print(f"  not solved: {last.get('message')} "
                      f"({last.get('stop_reason', '')}, "
                      f"{last.get('generations', '?')} generations)")
        print(f"{args.students} concurrent case-study solves, --time-limit {args.time_limit:g}: "
              f"{sum(1 for s, _, ev in runs if s == 200 and ev)} answered, {valid} valid plans, "
              f"queue places 1-{max(queued)}, all done in {wall:.1f} s; resident memory of "
              f"server and workers: {peak[0]:.0f} MB idle, peak {max(peak):.0f} MB")
    finally:
        proc.terminate()
        proc.wait(30)


if __name__ == "__main__":
    main()
