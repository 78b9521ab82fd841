"""Independent runs on a Dask cluster, each result handed back as it ends.

``planner experiment`` and ``planner benchmark`` both send runs that share
nothing to a scheduler (``--scheduler tcp://HOST:8786``) and store each
finished one at once, so that a sweep stopped anywhere resumes from its
CSV.  What the cluster gives them, and what this module leaves to Dask:

- a worker lost mid-run gives the run back: the scheduler hands the task
  of a dead worker to another (Dask's ``allowed-failures``), so no run is
  lost and none is stored twice (results come back once per task);
- a lost scheduler ends the sweep with :class:`ClusterLost` after every
  result that had come back was handed on: the caller's store holds them,
  and running the sweep again does the rest;
- Ctrl-C (or any error in the caller's handler) cancels what is queued.

Imports nothing of the planner but its errors (the lowest layer);
``distributed`` is imported when a cluster is asked for (an optional extra).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from concurrent.futures import CancelledError
from typing import Any, TypeVar

from planner.errors import PlannerError

T = TypeVar("T")
R = TypeVar("R")

#: seconds to wait for the scheduler: to connect, and to reconnect when it is lost
CONNECT_TIMEOUT = 30


class ClusterLost(PlannerError):
    """The scheduler went away before every run came back."""


def connect(scheduler: Any) -> tuple[Any, bool]:
    """A ``distributed.Client`` for an address (``tcp://host:port``) or the
    client given, and whether it is ours to close.  Raises PlannerError
    when ``distributed`` is missing or the scheduler cannot be reached."""
    try:
        import distributed
    except ImportError as exc:
        raise PlannerError("--scheduler needs dask.distributed: pip install "
                           "'planner[experiments]'") from exc
    if isinstance(scheduler, distributed.Client):
        return scheduler, False
    try:
        return distributed.Client(scheduler, timeout=CONNECT_TIMEOUT), True
    except (OSError, TimeoutError) as exc:
        raise PlannerError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from exc


def map_on_dask(func: Callable[..., R], items: Iterable[T], scheduler: Any,
                finished: Callable[[T, R], None], *, shared: Any = None) -> None:
    """Run ``func(item)`` (``func(shared, item)`` when ``shared`` is given:
    sent once to every worker) for every item on the cluster, and call
    ``finished(item, result)`` here as each run ends, in the order they end.

    Raises
    ------
    ClusterLost: the scheduler (or the connection to it) was lost; the runs
        finished before were handed to ``finished``.
    PlannerError: the scheduler cannot be reached.
    Whatever ``func`` raised in a worker, re-raised here (queued runs cancelled).
    """
    import distributed

    items = list(items)
    client, own = connect(scheduler)
    futures: list[Any] = []
    try:
        args = () if shared is None else (client.scatter(shared, broadcast=True),)
        futures = [client.submit(func, *args, item, pure=False) for item in items]
        of = {f.key: item for f, item in zip(futures, items)}
        for fut in distributed.as_completed(futures):
            try:
                result = fut.result()
            except CancelledError as exc:
                # the client cancels every future when it loses the scheduler
                raise ClusterLost(f"lost the Dask scheduler at {_address(client, scheduler)} "
                                  "before every run came back") from exc
            finished(of[fut.key], result)
    except BaseException:
        if futures and client.status == "running":
            client.cancel(futures)
        raise
    finally:
        if own:
            client.close()


def _address(client: Any, scheduler: Any) -> str:
    return scheduler if isinstance(scheduler, str) else str(getattr(client, "scheduler", "?"))
