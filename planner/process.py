"""What a command asks of its own process: its start, the garbage collector,
a hard deadline, a detached child and an immediate exit.

These are the parts of ``planner solve --time-limit`` (and of any command
that promises a wall-clock bound) that are about the interpreter, not about
planning, kept here so that the command modules read as what they answer.
The limit counts from the process's start (:func:`process_start`), so the
interpreter's own start and the imports count against it; it is enforced
by a timer thread (:class:`Wall`) that answers and ends the process even
when the main thread is inside numba's compiler, where it cannot be
interrupted.  Such a thread needs the GIL when it fires, which a full
collection holds for as long as it walks the heap: hence
:func:`freeze_heap` and :func:`pause_collector`.  Imports nothing of the
planner: the lowest layer.
"""

from __future__ import annotations

import gc
import os
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Callable, NoReturn


def process_start() -> float:
    """``time.monotonic()`` when this process started (Linux: its start
    time in /proc, so that the interpreter's start counts against a time
    limit); now where that cannot be read."""
    now = time.monotonic()
    try:
        with open("/proc/self/stat") as fh:
            ticks = int(fh.read().rsplit(")", 1)[1].split()[19])   # field 22, starttime
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return now
    return now - age if 0 <= age < 60 else now


def exit_now(code: int) -> NoReturn:
    """End the process with ``code`` at once, after flushing stdout and
    stderr: no interpreter teardown (seconds on a loaded machine after numba
    and a search, which a time limit would have to count), no waiting for
    the main thread (a wall fires while it may be compiling).  Only once
    every output is whole: plan files are renamed into place and closed."""
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except OSError:      # a closed pipe: nothing more can be said
        pass
    os._exit(code)


def freeze_heap() -> None:
    """Put what is alive now out of the collector's sight (``gc.freeze``):
    the parsed and grounded task, then what numba and the search build
    before the first generation, live to the end of a run, and a full
    collection walking them holds the GIL that a wall's timer needs."""
    gc.freeze()


def pause_collector() -> None:
    """No collection until :func:`resume_collector` (under a wall, between
    the loading and the first generation: the compile's garbage)."""
    gc.disable()


def resume_collector() -> None:
    """Freeze what the start of the search made and collect again."""
    gc.freeze()
    gc.enable()


@contextmanager
def collector_restored() -> Iterator[None]:
    """The collector as it was on entry, and nothing frozen, whatever ends
    the block (a caller from Python gets its interpreter back as it was)."""
    collecting = gc.isenabled()
    try:
        yield
    finally:
        gc.unfreeze()
        if collecting:
            gc.enable()


class Wall:
    """A hard deadline: at ``deadline`` (a ``time.monotonic()`` instant;
    None: never) a daemon thread calls ``on_wall()`` and ends the process
    with the exit status it returns (1 if it raises), unless the run has
    answered (:meth:`answer`) or is over (:meth:`close`) by then.  When
    ``grace()`` is true at the deadline the thread first waits up to
    ``grace_seconds`` for the run's own answer.  :attr:`lock` makes each
    output (a file written, the answer printed) happen whole, by one
    thread: hold it to write, and write nothing once :attr:`answered`.
    ``on_wall`` runs on the timer thread while the main thread may be
    importing: it must import nothing (another thread sees a module being
    imported half made)."""

    def __init__(self, deadline: float | None, on_wall: Callable[[], int],
                 grace: Callable[[], bool] = lambda: False, grace_seconds: float = 0.0) -> None:
        self.deadline = deadline
        self.lock = threading.Lock()
        self.answered = False
        self._on_wall, self._grace, self._grace_seconds = on_wall, grace, grace_seconds
        self._finished = threading.Event()
        self._timer: threading.Timer | None = None
        if deadline is not None:
            self._timer = threading.Timer(max(0.0, deadline - time.monotonic()), self._fire)
            self._timer.daemon = True
            self._timer.start()

    def answer(self, output: Callable[[], int]) -> int:
        """Give the run's own answer (``output`` writes it and returns the
        exit status), unless the wall has answered: then wait for the end."""
        with self.lock:
            if self.answered:       # the timer is ending the process
                threading.Event().wait()
            self.answered = True
            self._finished.set()
            self.cancel()
            return output()

    def cancel(self) -> None:
        """Stop the timer."""
        if self._timer is not None:
            self._timer.cancel()

    def close(self) -> None:
        """The run is over, answered or not: the timer does nothing now."""
        with self.lock:
            self.answered = True
            self.cancel()

    def _fire(self) -> None:
        if self._grace():
            self._finished.wait(self._grace_seconds)
        with self.lock:
            if self.answered:
                return
            self.answered = True
            try:
                code = self._on_wall()
            except BaseException:  # noqa: BLE001 - the process must end now, whatever happens
                code = 1
            exit_now(code)


def start_detached(cmd: list[str]) -> subprocess.Popen:
    """Start ``cmd`` in a session of its own, no input and no output, so
    that it outlives this process (a compile cut short by a wall then still
    completes for the next run)."""
    return subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def wait_for(done: Callable[[], bool], child: subprocess.Popen, poll: float = 0.2) -> None:
    """Wait until ``done()`` or until ``child`` has ended (if it failed, the
    caller does the work itself)."""
    while not done() and child.poll() is None:
        time.sleep(poll)
