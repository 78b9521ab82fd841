"""Threads that walk one batch of rows side by side.

The fitness kernel (:func:`planner.ga.sim.kernel.evaluate_rows`) releases the
GIL and writes only the rows it is given, so a batch split into
interleaved parts can be walked by several threads at once with the same
results as one walk.  Most of a run's time is that walk.  It is not the
default: on the two vCPUs of this project's machines two CPU-bound threads
each run at about half speed, so the lanes gained nothing there and cost a
second walk's scratch (README, "Speed"; docs/tuning.md#the-simulation-kernels).
Each lane walks with scratch of its own (:func:`planner.ga.sim.fitness._walk`
allocates it per call); the pool is the one state a :class:`Lanes` keeps.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from typing import Callable

import numpy as np

#: a batch smaller than this is walked by one thread (a hand-over to a worker
#: costs more than walking a few rows)
MIN_ROWS_PER_LANE = 8


class Lanes:
    """``n`` threads for :meth:`run`: the caller's own and ``n - 1`` workers,
    started on first use (and again in a forked child, whose copy of the
    pool has no threads)."""

    def __init__(self, n: int) -> None:
        self.n = max(1, int(n))
        self._pool: ThreadPoolExecutor | None = None
        self._pid = 0

    def run(self, walk: Callable[[np.ndarray], None], rows: np.ndarray) -> None:
        """``walk(part)`` for interleaved parts of ``rows``, side by side
        (rows of one part are spread over the batch: neighbouring rows of a
        batch tend to cost alike)."""
        k = min(self.n, len(rows) // MIN_ROWS_PER_LANE)
        if k < 2:
            walk(rows)
            return
        if self._pool is None or self._pid != os.getpid():
            self._pool = ThreadPoolExecutor(self.n - 1, thread_name_prefix="planner-lane")
            self._pid = os.getpid()
        done = [self._pool.submit(walk, rows[i::k]) for i in range(1, k)]
        walk(rows[0::k])
        for d in done:
            d.result()
