"""Seeded, independent runs of the genetic planner, in parallel and resumable.

An :class:`Experiment` is a list of settings (population, generations) and
a number of runs of each.  Run ``r`` of a setting gets its own integer seed,

    SeedSequence(seed, spawn_key=(population, generations, r)) -> 32 bits

the child that ``SeedSequence(seed).spawn`` would give at that key, so a
run's seed does not depend on which other settings or how many runs are
asked for, nor on how many workers share the work: the same run is the
same computation everywhere (and the Table II run at population 200 is the
Table III run at 500 generations).

Runs go to a local ``ProcessPoolExecutor`` (each worker parses and grounds
the task once, in its initializer) or, given a scheduler address or a
``distributed.Client``, to a Dask cluster.  Each finished run is appended to
``runs.csv`` (and its history to ``histories.jsonl``) and flushed at once,
so an interrupted experiment keeps every finished run, and running it again
skips them.  ``meta.json`` records what the folder holds; resuming into a
folder made with another problem, seed or GA configuration is refused.
"""

from __future__ import annotations

import hashlib
import json
import math
import multiprocessing
import os
import signal
import subprocess
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from planner import api
from planner.api import Loaded
from planner.errors import PlannerError
from planner.fileio import write_text_atomic
from planner.ga.config import GAConfig
from planner.ga.search.memory import check_memory
from planner.ga.sim.fitness import resolve_objective
from planner.grounding import ground
from planner.pddl import parse_domain, parse_problem
from planner.pddl.parser import read_source

POPULATIONS = (10, 20, 40, 80, 120, 160, 200, 250, 300, 350, 400, 500, 600)   # Table II
GENERATIONS = (50, 100, 150, 200, 250, 300, 400, 500, 600, 800, 1000)        # Table III
RUNS = 30


@dataclass(frozen=True)
class Setting:
    """One parameter setting of an experiment."""

    population: int
    generations: int


@dataclass(frozen=True)
class Experiment:
    """Settings x runs; ``varies`` names the parameter the tables list
    ("population" for Table II, "generations" for Table III)."""

    name: str
    varies: str
    settings: tuple[Setting, ...]
    runs: int
    seed: int

    def __post_init__(self) -> None:
        if self.varies not in ("population", "generations"):
            raise ValueError(f"varies must be population or generations, not {self.varies!r}")
        if self.runs < 1 or not self.settings:
            raise ValueError("an experiment needs a setting and a run")

    def specs(self) -> list["RunSpec"]:
        """Every run, setting by setting, with its seed."""
        return [RunSpec(s.population, s.generations, r, run_seed(self.seed, s, r))
                for s in self.settings for r in range(self.runs)]


def population_experiment(*, runs: int = RUNS, seed: int = 0,
                          populations: Sequence[int] = POPULATIONS,
                          generations: int = 500) -> Experiment:
    """Table II: populations 10-600, 500 generations each."""
    return Experiment("population", "population",
                      tuple(Setting(p, generations) for p in populations), runs, seed)


def generations_experiment(*, runs: int = RUNS, seed: int = 0,
                           generations: Sequence[int] = GENERATIONS,
                           population: int = 200) -> Experiment:
    """Table III: population 200, 50-1000 generations."""
    return Experiment("generations", "generations",
                      tuple(Setting(population, g) for g in generations), runs, seed)


def quick_experiment(name: str, *, runs: int = 2, seed: int = 0) -> Experiment:
    """A smoke test of ``name`` ("population" or "generations"): three small
    settings, a few runs, seconds instead of hours."""
    if name == "population":
        return population_experiment(runs=runs, seed=seed, populations=(10, 20, 40),
                                     generations=30)
    return generations_experiment(runs=runs, seed=seed, generations=(10, 20, 40), population=20)


def run_seed(seed: int, setting: Setting, run: int) -> int:
    """The integer seed of run ``run`` of ``setting`` (see the module docstring)."""
    ss = np.random.SeedSequence(seed, spawn_key=(setting.population, setting.generations, run))
    return int(ss.generate_state(1)[0])


@dataclass(frozen=True)
class RunSpec:
    """One run to do."""

    population: int
    generations: int
    run: int
    seed: int

    @property
    def key(self) -> tuple[int, int, int, int]:
        return (self.population, self.generations, self.run, self.seed)


@dataclass(frozen=True)
class RunResult:
    """One finished run.

    cost: the best individual's cost (eq. 5); feasible: all its penalties 0;
    valid: the project's validator accepted its plan; makespan: the
    validated plan's makespan (NaN when not valid); energy: eq. 3;
    seconds: wall time of the run in its worker (search and validation);
    generations_run: generations actually run.  ``best``, ``best_so_far``
    and ``mean`` are per-generation histories (index 0 = the initial
    population): the generation's best cost, the best so far, the mean cost.
    """

    population: int
    generations: int
    run: int
    seed: int
    cost: float
    feasible: bool
    valid: bool
    makespan: float
    energy: float
    seconds: float
    generations_run: int
    actions: int
    stop_reason: str
    best: tuple[float, ...] = field(default=(), repr=False)
    best_so_far: tuple[float, ...] = field(default=(), repr=False)
    mean: tuple[float, ...] = field(default=(), repr=False)

    @property
    def key(self) -> tuple[int, int, int, int]:
        return (self.population, self.generations, self.run, self.seed)

    @property
    def setting(self) -> Setting:
        return Setting(self.population, self.generations)


SCALAR_FIELDS = tuple(f.name for f in fields(RunResult) if f.name not in
                      ("best", "best_so_far", "mean"))
HISTORY_FIELDS = ("best", "best_so_far", "mean")


# -------------------------------------------------------------------- the job
@dataclass(frozen=True)
class Job:
    """What every run shares: the problem (as text, so that remote workers
    need no files) and the GA configuration the settings modify."""

    domain_text: str
    problem_text: str
    domain_file: str
    problem_file: str
    config: GAConfig

    @classmethod
    def from_files(cls, domain: str | os.PathLike[str], problem: str | os.PathLike[str],
                   config: GAConfig | None = None) -> "Job":
        return cls(read_source(domain), read_source(problem), str(domain), str(problem),
                   config if config is not None else GAConfig())

    @property
    def digest(self) -> str:
        """Identifies the problem: a hash of both texts."""
        h = hashlib.sha256(self.domain_text.encode())
        h.update(b"\0")
        h.update(self.problem_text.encode())
        return h.hexdigest()[:16]

    def load(self):
        """Parse and ground (raises PlannerError for bad input)."""
        domain = parse_domain(self.domain_text, self.domain_file)
        problem = parse_problem(self.problem_text, self.problem_file, domain=domain)
        return Loaded(domain, problem, ground(domain, problem))


# A worker process keeps its grounded task here between runs: the one piece
# of module state, and only in worker processes (the pool's initializer or
# a Dask worker's first run fills it), since a pool worker has nowhere else
# to keep what its runs share.
_LOADED: dict[str, Any] = {}


def _loaded(job: Job):
    key = job.digest
    if key not in _LOADED:
        _LOADED.clear()
        _LOADED[key] = job.load()
    return _LOADED[key]


def _init_worker(job: Job) -> None:
    """Pool initializer: leave Ctrl-C to the parent, ground the task once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _loaded(job)


def _rounded(values: Iterable[float]) -> tuple[float, ...]:
    return tuple(round(float(v), 4) for v in values)


def execute(job: Job, spec: RunSpec) -> RunResult:
    """Do one run (in a worker): evolve with the run's seed, validate."""
    loaded = _loaded(job)
    config = job.config.with_(population=spec.population, generations=spec.generations)
    # the objective named rather than "auto": the same search, and the answer
    # is the search's final plan by the paper's fitness, as its tables count
    # it (an "auto" run with a :metric answers with the best plan by metric)
    config = config.with_(objective=resolve_objective(loaded.task, config))
    t0 = time.perf_counter()
    outcome = api.solve(loaded, config, seed=spec.seed)
    seconds = time.perf_counter() - t0
    ev = outcome.evolution
    return RunResult(
        spec.population, spec.generations, spec.run, spec.seed,
        cost=float(ev.cost), feasible=bool(ev.feasible), valid=bool(outcome.solved),
        makespan=float(outcome.validation.makespan) if outcome.solved else math.nan,
        energy=float(ev.energy), seconds=seconds, generations_run=int(ev.generations),
        actions=len(outcome.scheduled.steps), stop_reason=str(ev.stop_reason),
        best=_rounded(s.best_cost for s in ev.history),
        best_so_far=_rounded(s.best_so_far for s in ev.history),
        mean=_rounded(s.mean_cost for s in ev.history))


# ------------------------------------------------------------------ storage
RUNS_CSV, HISTORIES, META = "runs.csv", "histories.jsonl", "meta.json"


def _trim_partial_line(path: Path) -> None:
    """Cut a last line left half-written by a kill, so that appending
    starts on a fresh line."""
    if not path.is_file() or path.stat().st_size == 0:
        return
    data = path.read_bytes()
    if not data.endswith(b"\n"):
        with path.open("r+b") as fh:
            fh.truncate(data.rfind(b"\n") + 1)


def _csv_value(v: Any) -> str:
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)  # exact: read back equal
    return str(v)


def _parse_value(name: str, text: str) -> Any:
    kind = {f.name: f.type for f in fields(RunResult)}[name]
    if kind == "bool":
        return text == "1"
    if kind == "int":
        return int(text)
    if kind == "float":
        return float(text)
    return text


class ResultStore:
    """The run files of one experiment folder, opened for appending.

    ``done`` maps the key of every finished run to its :class:`RunResult`
    (histories included).  :meth:`add` appends a run and flushes it.
    """

    def __init__(self, folder: str | os.PathLike[str], meta: dict[str, Any]) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self._check_meta(meta)
        for name in (RUNS_CSV, HISTORIES):
            _trim_partial_line(self.folder / name)
        self.done: dict[tuple[int, int, int, int], RunResult] = read_runs(self.folder)
        csv_path = self.folder / RUNS_CSV
        new = not csv_path.is_file() or csv_path.stat().st_size == 0
        self._csv = csv_path.open("a", encoding="utf-8", newline="")
        self._hist = (self.folder / HISTORIES).open("a", encoding="utf-8")
        if new:
            self._csv.write(",".join(SCALAR_FIELDS) + "\n")
            self._csv.flush()

    def _check_meta(self, meta: dict[str, Any]) -> None:
        path = self.folder / META
        if path.is_file():
            old = json.loads(path.read_text(encoding="utf-8"))
            keys = ("experiment", "seed", "problem_digest", "config")
            if any(old.get(k) != meta.get(k) for k in keys):
                changed = [k for k in keys if old.get(k) != meta.get(k)]
                raise PlannerError(
                    f"{self.folder} holds runs of another experiment (different "
                    f"{', '.join(changed)}); choose another --out folder or delete it")
        write_text_atomic(path, json.dumps(meta, indent=2) + "\n")

    def add(self, result: RunResult) -> None:
        """Append one run (history first: a run counts as done once its CSV
        row is written)."""
        hist = {"key": list(result.key)} | {k: list(getattr(result, k)) for k in HISTORY_FIELDS}
        self._hist.write(json.dumps(hist, separators=(",", ":")) + "\n")
        self._hist.flush()
        row = ",".join(_csv_value(getattr(result, k)) for k in SCALAR_FIELDS)
        self._csv.write(row + "\n")
        self._csv.flush()
        self.done[result.key] = result

    def close(self) -> None:
        self._csv.close()
        self._hist.close()

    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_runs(folder: str | os.PathLike[str]) -> dict[tuple[int, int, int, int], RunResult]:
    """The finished runs stored in ``folder`` (rows cut short are ignored)."""
    folder = Path(folder)
    histories: dict[tuple, dict] = {}
    hpath = folder / HISTORIES
    if hpath.is_file():
        for line in hpath.read_text(encoding="utf-8").splitlines():
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            histories[tuple(rec["key"])] = rec
    runs: dict[tuple[int, int, int, int], RunResult] = {}
    cpath = folder / RUNS_CSV
    if not cpath.is_file():
        return runs
    lines = cpath.read_text(encoding="utf-8").split("\n")
    if not lines or lines[0].strip() != ",".join(SCALAR_FIELDS):
        raise PlannerError(f"{cpath} is not a runs file of this version (unexpected header)")
    for line in lines[1:]:
        cells = line.split(",")
        if len(cells) != len(SCALAR_FIELDS):
            continue  # empty or cut short
        values = {k: _parse_value(k, c) for k, c in zip(SCALAR_FIELDS, cells)}
        key = (values["population"], values["generations"], values["run"], values["seed"])
        hist = histories.get(key, {})
        runs[key] = RunResult(**values, **{k: tuple(hist.get(k, ())) for k in HISTORY_FIELDS})
    return runs


# ------------------------------------------------------------------ running
@dataclass(frozen=True)
class ExperimentOutcome:
    """Every run of the experiment stored in the folder (``results``, in
    setting and run order), how many of them this call did, and whether it
    was interrupted before the end."""

    experiment: Experiment
    results: tuple[RunResult, ...]
    new_runs: int
    interrupted: bool
    folder: Path

    @property
    def complete(self) -> bool:
        return len(self.results) == len(self.experiment.specs())


def meta_for(experiment: Experiment, job: Job) -> dict[str, Any]:
    """What ``meta.json`` records about an experiment."""
    config = {k: v for k, v in job.config.as_dict().items() if k not in ("population",
                                                                         "generations")}
    return {"experiment": experiment.name, "varies": experiment.varies,
            "seed": experiment.seed, "runs": experiment.runs,
            "settings": [asdict(s) for s in experiment.settings],
            "domain": job.domain_file, "problem": job.problem_file,
            "problem_digest": job.digest, "config": config, "code": code_version()}


def code_version() -> str | None:
    """The planner's git commit (``+dirty`` with local changes), when it runs
    from a checkout: the GA changes, and a table should say which one made it.
    Recorded, not checked on resume."""
    root = Path(__file__).resolve().parent.parent.parent
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, text=True,
                              capture_output=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "planner"], cwd=root,
                               text=True, capture_output=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    if head.returncode != 0:
        return None
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def run_experiment(experiment: Experiment, job: Job, folder: str | os.PathLike[str], *,
                   workers: int | None = None, scheduler: Any = None,
                   on_result: Callable[[RunResult], None] | None = None,
                   progress: bool = False) -> ExperimentOutcome:
    """Do the runs of ``experiment`` not yet stored in ``folder``.

    Parameters
    ----------
    experiment, job: what to run, on what.
    folder: the results folder (created; resumed when it holds runs).
    workers: local worker processes (default ``os.cpu_count()``).
    scheduler: a Dask scheduler address ("tcp://host:port") or a
        ``distributed.Client``; None runs locally.
    on_result: called in this process with each finished run.
    progress: show a tqdm bar of finished runs on stderr.

    Returns
    -------
    ExperimentOutcome; ``interrupted`` is set when Ctrl-C stopped it (the
    finished runs are stored, unfinished ones dropped).

    Raises
    ------
    PlannerError: bad input (the problem does not parse or ground), a
        folder holding another experiment's runs, or (OptionError) runs that
        need more memory than is available, local workers all at once.
    """
    loaded = job.load()  # bad input fails here, with its message, not in a worker
    specs = experiment.specs()
    workers = workers or os.cpu_count() or 1
    if specs and scheduler is None and loaded.task.num_actions:
        _check_memory(loaded.task, job.config, specs, min(workers, len(specs)))
    interrupted = False
    with ResultStore(folder, meta_for(experiment, job)) as store:
        todo = [s for s in specs if s.key not in store.done]
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(specs), initial=len(specs) - len(todo), unit="run",
                       desc=experiment.name, leave=False)

        def finished(result: RunResult) -> None:
            store.add(result)
            if bar is not None:
                bar.update(1)
                bar.set_postfix_str(f"last cost {result.cost:.1f}", refresh=False)
            if on_result is not None:
                on_result(result)

        before = len(store.done)
        try:
            if todo:
                if scheduler is None:
                    _run_local(job, todo, workers, finished)
                else:
                    _run_dask(job, todo, scheduler, finished)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            if bar is not None:
                bar.close()
        done = store.done
        results = tuple(done[s.key] for s in specs if s.key in done)
        return ExperimentOutcome(experiment, results, len(done) - before, interrupted,
                                 Path(folder))


def _check_memory(task, config: GAConfig, specs: list[RunSpec], workers: int) -> None:
    """Refuse before any worker starts (and before the results folder is
    touched) when the largest population of the runs, in every local worker
    at once, cannot fit in memory (OptionError)."""
    largest = max(specs, key=lambda s: s.population)
    check_memory(task, config.with_(population=largest.population,
                                    generations=largest.generations), workers=workers)


def _context():
    """Start workers clean (no threads or locks inherited from this process):
    from a fork server that has the planner imported already, so a worker
    starts in milliseconds rather than the seconds numba's import takes; by
    spawning where there is no fork server."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["planner.experiments.runner", "planner.api", "planner.ga"])
        return ctx
    return multiprocessing.get_context("spawn")


def _run_local(job: Job, todo: list[RunSpec], workers: int,
               finished: Callable[[RunResult], None]) -> None:
    pool = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=_context(),
                               initializer=_init_worker, initargs=(job,))
    try:
        futures = [pool.submit(execute, job, spec) for spec in todo]
        for fut in as_completed(futures):
            finished(fut.result())
    except BaseException:
        # Ctrl-C or a failed run: drop what is queued and stop the workers
        # now rather than after their current (possibly minutes-long) runs.
        procs = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.terminate()
        for p in procs:
            p.join(timeout=5)
        raise
    pool.shutdown(wait=True)


def _run_dask(job: Job, todo: list[RunSpec], scheduler: Any,
              finished: Callable[[RunResult], None]) -> None:
    """The runs on a Dask cluster (:func:`planner.cluster.map_on_dask`): the
    job sent once to every worker, each result stored as it comes back."""
    from planner.cluster import map_on_dask

    map_on_dask(execute, todo, scheduler, lambda spec, result: finished(result), shared=job)
