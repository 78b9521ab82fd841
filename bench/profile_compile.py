"""Where a cold compile's processor time goes, per numba function (not a test).

    python bench/profile_compile.py              # one process, no compiling child
    python bench/profile_compile.py --child      # as a user's run (warmup's child on)

Runs the README's first command (``planner solve domains/blocksworld.pddl
problems/blocksworld/p01.pddl --seed 1``) in this process with numba's cache
in a fresh empty directory, and listens to numba's ``numba:compile`` events
(:mod:`numba.core.event`): each function's own compile (its callees' compiles
taken out), in processor seconds of this process, and how many signatures it
compiled (more than one: a call site typed differently).  With ``--child``
the child's share is not seen here (it shows as functions loaded, not
compiled); without it the table is the whole compile on one core.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", action="store_true", help="keep warmup's compiling child")
    ap.add_argument("--passes", action="store_true", help="also each compiler pass's own CPU")
    args = ap.parse_args()
    cache = tempfile.mkdtemp(prefix="numba-cold-")
    os.environ["NUMBA_CACHE_DIR"] = cache
    sys.path.insert(0, str(ROOT))
    os.chdir(ROOT)
    t0, c0 = time.perf_counter(), time.process_time()
    from numba.core import event as ev

    own: dict[str, float] = defaultdict(float)
    sigs: dict[str, int] = defaultdict(int)
    argtypes: dict[str, list] = defaultdict(list)
    stack: list[list] = []   # [name, cpu at start, callees' cpu]

    class Listener(ev.Listener):
        def on_start(self, event):
            name = event.data["dispatcher"].py_func.__qualname__
            argtypes[name].append(event.data["args"])
            stack.append([name, time.process_time(), 0.0])

        def on_end(self, event):
            name, start, inner = stack.pop()
            total = time.process_time() - start
            own[name] += total - inner
            sigs[name] += 1
            if stack:
                stack[-1][2] += total

    ev.register("numba:compile", Listener())
    passes: dict[str, float] = defaultdict(float)
    pstack: list[list] = []   # [pass name, cpu at start, nested cpu]

    class Passes(ev.Listener):
        def on_start(self, event):
            pstack.append([event.data["name"].split(" [")[0], time.process_time(), 0.0])

        def on_end(self, event):
            name, start, inner = pstack.pop()
            total = time.process_time() - start
            passes[name] += total - inner
            if pstack:
                pstack[-1][2] += total

    if args.passes:
        ev.register("numba:run_pass", Passes())
    llvm: dict[str, float] = defaultdict(float)
    if args.passes:   # LLVM's own work inside numba's lowering
        from numba.core import codegen

        def timed(cls, name):
            f = getattr(cls, name)

            def wrapper(*a, **k):
                c = time.process_time()
                try:
                    return f(*a, **k)
                finally:
                    llvm[name] += time.process_time() - c
            setattr(cls, name, wrapper)
        for name in ("_optimize_functions", "_optimize_final_module"):
            timed(codegen.CPUCodeLibrary, name)
        timed(codegen.JITCodeLibrary, "_finalize_specific")
        import llvmlite.binding as llb
        f_parse = llb.parse_assembly

        def parse(*a, **k):
            c = time.process_time()
            try:
                return f_parse(*a, **k)
            finally:
                llvm["parse_assembly"] += time.process_time() - c
        codegen.ll.parse_assembly = parse
    from planner.ga.sim import warmup
    joined: list[float] = []
    if not args.child:
        warmup.start = lambda model, achievers, grow=None: None
    else:   # how long this process waits for the child, and when
        join = warmup.join

        def timed_join():
            if warmup._child is not None:
                w0 = time.perf_counter()
                join()
                joined.extend((w0 - t0, time.perf_counter() - w0))
        warmup.join = timed_join
        import planner.ga.search.mutation as mutation
        mutation.warmup = warmup
    from planner import cli

    c_imp = time.process_time() - c0
    try:
        cli.main(["solve", "domains/blocksworld.pddl", "problems/blocksworld/p01.pddl",
                  "--seed", "1"])
    except SystemExit:
        pass
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"\n{'function':28s} {'own cpu s':>9s} {'sigs':>4s}", file=sys.stderr)
    for name, s in sorted(own.items(), key=lambda kv: -kv[1]):
        print(f"{name:28s} {s:9.2f} {sigs[name]:4d}", file=sys.stderr)
    for name, sl in argtypes.items():
        if len(sl) > 1 and not name.startswith("ol_"):
            print(f"{name}: " + " | ".join(", ".join(str(t)[:40] for t in a) for a in sl),
                  file=sys.stderr)
    for name, t in sorted(passes.items(), key=lambda kv: -kv[1])[:12]:
        print(f"pass {name:40s} {t:6.2f}", file=sys.stderr)
    for name, t in llvm.items():
        print(f"llvm {name:40s} {t:6.2f}", file=sys.stderr)
    print(f"{'all compiles':28s} {sum(own.values()):9.2f}", file=sys.stderr)
    if joined:
        print(f"waited {joined[1]:.1f} s for the child from {joined[0]:.1f} s on", file=sys.stderr)
    print(f"this process: {cpu:.1f} s cpu ({c_imp:.1f} s importing the CLI), {wall:.1f} s wall",
          file=sys.stderr)


if __name__ == "__main__":
    main()
