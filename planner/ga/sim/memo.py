"""The kernel's results for chromosomes a run has already simulated.

A GA population converges: many of the children a generation sends to
the kernel are copies of a chromosome seen before (crossover of two equal
parents, a mutation undone by the next one, the same repair of the same
parent), and others repeat another child of the same generation (the case
study's shares: docs/tuning.md#the-simulation-kernels).  The walk of a row
depends on its genes alone, so its result can be copied instead of
simulated again, with no change to any result.  :class:`FitnessMemo` holds
the raw kernel outputs of the last ``capacity`` distinct chromosomes in
fixed arrays (a ring: the oldest is forgotten first), so its memory is
bounded and known when it is made.

A chromosome's key is its genes up to the last active one: trailing
inactive genes change no step, so a row widened by :func:`resize` keeps
its key.
"""

from __future__ import annotations

import numpy as np

#: the memo's bytes at most (a few generations of a large task's rows)
MEMO_BYTES = 16 * 2**20
#: distinct chromosomes kept at most (more than the case study's run sees:
#: docs/tuning.md#the-simulation-kernels)
MEMO_ROWS = 32768


class FitnessMemo:
    """Raw kernel outputs by chromosome (see the module docstring).

    The arrays are those of :class:`planner.ga.sim.fitness.Fitness`'s raw
    terms: ``counts``, ``makespan``, ``sum_agent_time``, ``energy``,
    ``fail``, ``final_facts``, ``fail_facts``, ``agent_end``, allocated by
    :meth:`reserve` (which the owning model calls when it is made) or else
    at the first :meth:`keep`, shaped as its outputs.
    """

    def __init__(self) -> None:
        self.capacity = 0
        self.slot: dict[bytes, int] = {}
        self.keys: list[bytes | None] = []
        self.next = 0
        self.arrays: tuple[np.ndarray, ...] = ()

    def reserve(self, n_counts: int, n_facts: int, n_agents: int,
                capacity: int | None = None) -> None:
        """Room for ``capacity`` distinct chromosomes (None: as many as
        :data:`MEMO_BYTES` holds, at most :data:`MEMO_ROWS`); forgets any
        kept."""
        row_bytes = 4 * n_counts + 24 + 16 + 2 * n_facts + 8 * n_agents + 120
        if capacity is None:
            capacity = max(1, min(MEMO_ROWS, MEMO_BYTES // row_bytes))
        self.capacity = capacity
        self.slot = {}
        self.keys = [None] * capacity
        self.next = 0
        self.arrays = (np.zeros((capacity, n_counts), dtype=np.int32), np.zeros(capacity),
                       np.zeros(capacity), np.zeros(capacity),
                       np.zeros((capacity, 4), dtype=np.int32),
                       np.zeros((capacity, n_facts), dtype=np.bool_),
                       np.zeros((capacity, n_facts), dtype=np.bool_),
                       np.zeros((capacity, n_agents)))

    @staticmethod
    def keys_of(pop: np.ndarray, rows: np.ndarray) -> list[bytes]:
        """The key of each of ``pop[rows]``: its genes up to the last active one."""
        sub = pop[rows]
        active = sub != 0
        ends = np.where(active.any(axis=1), sub.shape[1] - np.argmax(active[:, ::-1], axis=1), 0)
        return [sub[i, :e].tobytes() for i, e in enumerate(ends.tolist())]

    def split(self, keys: list[bytes], rows: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[bytes]]:
        """Sort ``rows`` (with their ``keys``) into those known, with their
        slots, and those to simulate: the first row of each new key (and its
        key), and the later rows of the same key with the row they copy."""
        known, slots, todo, todo_keys, same, first = [], [], [], [], [], []
        fresh: dict[bytes, int] = {}
        for r, k in zip(rows.tolist(), keys):
            s = self.slot.get(k)
            if s is not None:
                known.append(r)
                slots.append(s)
            elif k in fresh:
                same.append(r)
                first.append(fresh[k])
            else:
                fresh[k] = r
                todo.append(r)
                todo_keys.append(k)
        as_rows = lambda x: np.array(x, dtype=np.int64)  # noqa: E731
        return (as_rows(known), as_rows(slots), as_rows(todo),
                np.stack([as_rows(same), as_rows(first)]), todo_keys)

    def recall(self, out: tuple[np.ndarray, ...], rows: np.ndarray, slots: np.ndarray) -> None:
        """Copy the kept results of ``slots`` into rows ``rows`` of ``out``."""
        if len(rows):
            for dst, src in zip(out, self.arrays):
                dst[rows] = src[slots]

    def keep(self, out: tuple[np.ndarray, ...], rows: np.ndarray, keys: list[bytes]) -> None:
        """Remember the results in rows ``rows`` of ``out`` under ``keys``."""
        n = len(rows)
        if n == 0:
            return
        if not self.arrays:
            self.reserve(out[0].shape[1], out[5].shape[1], out[7].shape[1])
        if n > self.capacity:
            rows, keys = rows[-self.capacity:], keys[-self.capacity:]
            n = self.capacity
        slots = (self.next + np.arange(n)) % self.capacity
        self.next = int(slots[-1] + 1) % self.capacity
        for s, k in zip(slots.tolist(), keys):
            old = self.keys[s]
            if old is not None:
                del self.slot[old]
            self.keys[s] = k
            self.slot[k] = s
        for dst, src in zip(self.arrays, out):
            dst[slots] = src[rows]
