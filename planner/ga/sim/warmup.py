"""The first search's cold compile on two cores.

On an empty numba cache the first search compiles the kernels one after the
other, on one core, for most of its run.  :func:`start` forks a child that
compiles part of them (:data:`ASIDE`: some stages of
:func:`planner.ga.sim.kernel.evaluate_rows`, then
:func:`planner.ga.sim.kernel.insert_achievers`) into numba's on-disk cache while
this process compiles the rest (:data:`HERE` first, then in its natural
order); a dispatcher reads the
cache whenever it meets a signature it has not compiled, so this process
loads what the child has written by then.  Nothing else changes: the
machine code is numba's either way, and a child that is slow, fails, or
predicts a signature wrongly only costs its own work (this process then
compiles that part itself).  :func:`join` waits for the child before this
process would compile insert_achievers itself.

Only from a single-threaded process on Linux (a fork copies one thread; a
lock another thread holds would never be released in the child), and only
when the cache lacks the kernels (:func:`planner.ga.sim.kernel.in_cache`).
"""

from __future__ import annotations

import os
import sys
import threading
import time

import numpy as np
from numba import typeof, types

from planner.ga.sim import kernel

#: the stages of evaluate_rows the child compiles first, in this order:
#: the costliest of those this process's typing of evaluate_rows reaches
#: late; then insert_achievers, which this process needs only after its
#: own share
ASIDE = ("_earliest_start", "_restore")
#: the stages this process compiles first, before the h_add kernel and
#: evaluate_rows: ones it would compile anyway, late in its typing of
#: evaluate_rows; compiled first they give the child a lead of some
#: seconds on the stages it compiles (else it may lose the race by a
#: fraction of a second on a loaded machine, and both compile the same
#: stage); the step itself (``_step``, ``_unsat``, ``_apply``) is inlined
#: into evaluate_rows, so it is compiled with it, here
HERE = ("_finish", "_book")
#: at most this long :func:`join` waits for the child (seconds), then
#: stops it and compiles on its own
JOIN_TIMEOUT = 120.0

_child: int | None = None


def start(model, achievers, grow=None) -> None:
    """Fork the compiling child for ``model`` (a
    :class:`planner.ga.sim.fitness.FitnessModel`) and ``achievers`` (the
    informed operators', None without them) when the kernels are not
    cached; otherwise (or where a fork is unsafe) do nothing.  ``grow`` is
    the informed growth's warm-up call
    (:func:`planner.ga.search.mutation.warm_insert_achiever`), which the
    child calls once to compile insert_achievers as the search calls it:
    passed in, since the operators sit above this room."""
    global _child
    if _child is not None:    # a search that never needed insert_achievers
        try:
            if os.waitpid(_child, os.WNOHANG) != (0, 0):
                _child = None
        except ChildProcessError:
            _child = None
    if (_child is not None or not sys.platform.startswith("linux")
            or threading.active_count() != 1 or kernel.in_cache()):
        return
    try:
        pid = os.fork()
    except OSError:
        return
    if pid:
        _child = pid
        try:
            sigs = signatures(model)
            for name in HERE:
                getattr(kernel, name).compile(sigs[name])
        except Exception:   # a speed-up only: the search compiles them anyway
            pass
        return
    code = 1
    try:      # the child: quiet, then compile, then leave without cleanup
        null = os.open(os.devnull, os.O_RDWR)
        for fd in (0, 1, 2):
            os.dup2(null, fd)
        _compile_aside(model, achievers, grow)
        code = 0
    finally:
        os._exit(code)


def join() -> None:
    """Wait (a bounded time) for the child :func:`start` forked, if any."""
    global _child
    if _child is None:
        return
    pid, _child = _child, None
    deadline = time.monotonic() + JOIN_TIMEOUT
    try:
        while os.waitpid(pid, os.WNOHANG) == (0, 0):
            if time.monotonic() > deadline:
                os.kill(pid, 9)
                os.waitpid(pid, 0)
                return
            time.sleep(0.05)
    except ChildProcessError:
        pass


def signatures(model) -> dict:
    """The signatures evaluate_rows calls the :data:`ASIDE` and :data:`HERE`
    stages with, for ``model``'s bundles (a test checks them against
    numba's cache)."""
    i64, i32, f64, b1 = types.int64, types.int32, types.float64, types.boolean
    work = typeof(kernel.work(1, 1, 1, 1, 1, 1))
    cond, eff, tm, goal = (typeof(b) for b in model.bundles)
    snap = typeof(kernel.snapshots(1, 1, 1, 0))
    counts_row = types.Array(i32, 1, "C")
    # as planner.ga.sim.fitness.evaluate makes it
    out = typeof(kernel.Out(np.zeros((1, kernel.N_COUNTS), np.int32), np.zeros(1), np.zeros(1),
                            np.zeros(1), np.zeros((1, 4), np.int32), np.zeros((1, 1), np.bool_),
                            np.zeros((1, 1), np.bool_), np.zeros((1, 1))))
    return {"_restore": (work, snap, i64, counts_row),
            "_earliest_start": (i32, f64, i64, work, tm, f64, i64),
            "_finish": (i64, work, goal, out, b1, f64),
            "_book": (i32, i64, f64, f64, b1, i64, work, tm)}


def _compile_aside(model, achievers, grow) -> None:
    """Compile :data:`ASIDE` with the signatures evaluate_rows calls them
    with, then insert_achievers by a call like the search's (``grow``)."""
    sigs = signatures(model)
    for name in ASIDE:
        getattr(kernel, name).compile(sigs[name])
    if achievers is not None and grow is not None:
        enc, c = model.encoding, model.compiled
        pop = np.zeros((1, 4), dtype=np.int32)
        grow(pop, enc=enc, achievers=achievers, compiled=c)
