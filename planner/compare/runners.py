"""Running one planner on one pair of files, in its own process, with a time limit.

Every run is a child process (``python -m planner.compare.runners``) in its
own session: a planner that hangs is killed with its whole process group
(Fast Downward, ENHSP and LPG run further programs) when the time limit and
a start-up allowance have passed, and one that crashes takes only its child
down.  The child reads the files (UP's ``PDDLReader`` for the UP engines,
:mod:`planner.api` for the genetic planner), solves, converts the plan to
the project's :class:`~planner.plans.plan.Plan` and writes a JSON report to
a file the parent named; the parent never imports unified-planning.

Planner names: ``genetic`` (this project), the unified-planning engines of
:data:`ENGINES`, or ``module:function``, a callable
``function(domain, problem, time_limit, seed) -> dict`` (keys of the JSON
report, see :func:`_child_report`) imported in the child: a hook for
planners of one's own, and for tests.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from planner.errors import PlannerError, UnsupportedRequirementError

if TYPE_CHECKING:   # imported where used: building the command line's parser reads
    from planner.plans.plan import Plan   # KNOWN_PLANNERS, and must stay quick

GENETIC = "genetic"

#: planner name -> (UP engine name, Python module that provides it)
ENGINES: dict[str, tuple[str, str]] = {
    "fast-downward": ("fast-downward", "up_fast_downward"),
    "pyperplan": ("pyperplan", "up_pyperplan"),
    "aries": ("aries", "up_aries"),
    "tamer": ("tamer", "up_tamer"),
    "enhsp": ("enhsp", "up_enhsp"),
    "lpg": ("lpg", "up_lpg"),
}

#: every planner ``--planners`` knows by name, in table order
KNOWN_PLANNERS: tuple[str, ...] = (GENETIC,) + tuple(ENGINES)

#: seconds allowed beyond the time limit for starting the child (imports, JIT)
STARTUP_GRACE = 10.0

#: engines that take a seed: LPG-td's local search draws its restarts from
#: ``-seed`` (it runs as its own program, :mod:`planner.compare.lpg`); the
#: others are deterministic or take none, so a sweep runs them once, not
#: once per seed
SEEDED_ENGINES = frozenset({"lpg"})


class RunStatus(str, Enum):
    """The outcome of one run, as the table shows it."""

    SOLVED = "solved"
    UNSOLVED = "unsolved"
    TIMEOUT = "timeout"
    ERROR = "error"
    NOT_INSTALLED = "not installed"
    UNSUPPORTED = "unsupported"


@dataclass(frozen=True)
class RunResult:
    """One planner's answer before it is validated.

    ``seconds`` is the time the planner took to solve (reading the files
    excluded); ``reason`` says why a run is not ``solved`` (or carries a
    remark); ``plan`` is the plan it returned, if any.  ``first_seconds``
    and ``final_seconds``: on the same clock, when the planner had its
    first plan and the plan it returned (an anytime planner's improvements;
    both ``seconds`` for a planner that answers once); ``wall_seconds``:
    the child process from its start to its end, as the parent saw it
    (imports and reading the files included).  ``tolerance``: the
    separation of happenings the planner keeps, when it is below VAL's
    default and its plans are checked at it (LPG-td's).  ``reader``: whose
    reading of the files a UP engine got (``up`` or ``planner``, see
    :func:`_read_for_engine`), "" for the others.
    """

    planner: str
    status: RunStatus
    seconds: float | None = None
    plan: Plan | None = None
    reason: str = ""
    first_seconds: float | None = None
    final_seconds: float | None = None
    wall_seconds: float | None = None
    tolerance: float | None = None
    reader: str = ""

    def __post_init__(self) -> None:
        if self.status is RunStatus.SOLVED and self.plan is None:
            raise ValueError("a solved run needs a plan")


def missing_requirement(planner: str) -> str | None:
    """Why ``planner`` cannot run here (not installed), or None when it can."""
    if planner == GENETIC or ":" in planner:
        return None
    if planner not in ENGINES:
        return f"unknown planner; known: {', '.join(KNOWN_PLANNERS)}"
    _, module = ENGINES[planner]
    if importlib.util.find_spec(module) is None:
        return f"Python package {module.replace('_', '-')} is not installed"
    if planner == "enhsp" and shutil.which("java") is None:
        return "ENHSP needs Java, which is not on the PATH"
    return None


def installed_planners() -> list[str]:
    """The known planners that can run on this machine, genetic first."""
    return [p for p in KNOWN_PLANNERS if missing_requirement(p) is None]


def takes_seed(planner: str) -> bool:
    """Whether a run of ``planner`` depends on its seed: the genetic planner,
    the engines of :data:`SEEDED_ENGINES` and ``module:function``
    planners (which are handed one)."""
    return planner == GENETIC or ":" in planner or planner in SEEDED_ENGINES


def parse_planners(text: str | None) -> list[str]:
    """The ``--planners`` list: comma-separated names; None -> the installed ones."""
    if not text:
        return installed_planners()
    names = [n.strip() for n in text.split(",") if n.strip()]
    return list(dict.fromkeys(names))


# ------------------------------------------------------------------ parent
def _plan_from_json(data: dict[str, Any] | None) -> Plan | None:
    from planner.plans.plan import Plan, PlanStep

    if not data:
        return None
    steps = tuple(PlanStep(s["name"], tuple(s["args"]), start=s.get("start"),
                           duration=s.get("duration")) for s in data["steps"])
    return Plan(steps, temporal=bool(data["temporal"]))


def _tail(path: Path, lines: int = 3) -> str:
    try:
        text = path.read_text(errors="replace").strip().splitlines()
    except OSError:
        return ""
    return " | ".join(t.strip() for t in text[-lines:])


def run_planner(planner: str, domain: str | os.PathLike[str], problem: str | os.PathLike[str],
                *, time_limit: float, seed: int = 0, ga_options: dict[str, Any] | None = None,
                grace: float = STARTUP_GRACE) -> RunResult:
    """Run one planner on one problem in a child process; never raises for its faults.

    Parameters
    ----------
    planner:
        A name of :data:`KNOWN_PLANNERS` or ``module:function``.
    time_limit:
        Seconds the planner may search (passed to it as its timeout); the
        child is killed, with every process it started, at
        ``time_limit + grace`` seconds of wall time and the run is a timeout,
        unless it wrote a report before (the genetic planner writes each
        better valid plan): then that plan is its answer, noted as killed.
    seed:
        For the genetic planner, ``module:function`` planners and the
        engines of :data:`SEEDED_ENGINES` (the others take none).
    ga_options:
        Fields of :class:`planner.ga.GAConfig` for the genetic planner
        (``time_limit`` is always ``time_limit``).
    """
    why = missing_requirement(planner)
    if why is not None:
        status = RunStatus.ERROR if why.startswith("unknown") else RunStatus.NOT_INSTALLED
        return RunResult(planner, status, reason=why)
    with tempfile.TemporaryDirectory(prefix="planner-run-") as tmp:
        report = Path(tmp) / "report.json"
        err_path = Path(tmp) / "stderr.txt"
        cmd = [sys.executable, "-m", "planner.compare.runners", planner, str(domain),
               str(problem), repr(float(time_limit)), str(int(seed)), str(report),
               json.dumps(ga_options or {})]
        env = dict(os.environ)
        cwd = os.getcwd()  # keep module:function planners importable from here
        env["PYTHONPATH"] = cwd + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        t0 = time.monotonic()
        data = None
        with open(err_path, "w") as err, open(os.devnull, "w") as out:
            proc = subprocess.Popen(cmd, stdout=out, stderr=err, env=env,
                                    start_new_session=True)
            try:
                code = proc.wait(timeout=time_limit + grace)
            except subprocess.TimeoutExpired:
                _kill_group(proc)
                wall = time.monotonic() - t0
                killed = f"killed after {wall:.1f} s (time limit {time_limit:g} s)"
                if not report.is_file():
                    return RunResult(planner, RunStatus.TIMEOUT, seconds=float(time_limit),
                                     reason=killed, wall_seconds=wall)
                # an anytime planner's last plan before the wall (its interim report)
                data = json.loads(report.read_text())
                data["seconds"], data["reason"] = float(time_limit), f"{killed}: its last plan"
            finally:
                _kill_group(proc)  # children left behind by a planner that exited
            wall = time.monotonic() - t0
        if data is None:
            if not report.is_file():
                tail = _tail(err_path)
                return RunResult(planner, RunStatus.ERROR,
                                 reason=f"the planner process exited with code {code}"
                                        + (f": {tail}" if tail else ""), wall_seconds=wall)
            data = json.loads(report.read_text())
    plan = _plan_from_json(data.get("plan"))
    status = RunStatus(data["status"])
    if status is RunStatus.SOLVED and plan is None:
        status = RunStatus.ERROR
        data["reason"] = "reported solved but returned no plan"
    seconds = data.get("seconds")
    first = final = None
    if status is RunStatus.SOLVED:   # a planner that answers once: its plan came at its end
        first = data.get("first_seconds", seconds)
        final = data.get("final_seconds", seconds)
    return RunResult(planner, status, seconds=seconds, plan=plan,
                     reason=data.get("reason", ""), first_seconds=first,
                     final_seconds=final, wall_seconds=wall, tolerance=data.get("tolerance"),
                     reader=data.get("reader", ""))


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    proc.wait()


# ------------------------------------------------------------------- child
def _plan_json(plan: Plan | None) -> dict[str, Any] | None:
    if plan is None:
        return None
    return {"temporal": plan.temporal,
            "steps": [{"name": s.name, "args": list(s.args), "start": s.start,
                       "duration": s.duration} for s in plan.steps]}


def _child_report(status: RunStatus, seconds: float | None = None, plan: Plan | None = None,
                  reason: str = "", **times: float | None) -> dict[str, Any]:
    """The JSON report; ``times``: ``first_seconds`` and ``final_seconds``
    of an anytime planner (absent: both are ``seconds``)."""
    return {"status": status.value, "seconds": seconds, "plan": _plan_json(plan),
            "reason": reason, **{k: v for k, v in times.items() if v is not None}}


def _run_genetic(domain: str, problem: str, time_limit: float, seed: int,
                 options: dict[str, Any],
                 interim: Callable[[dict[str, Any]], None] | None = None) -> dict[str, Any]:
    """The genetic planner's report; ``interim(report)`` is given the report
    so far at each better valid plan (a run killed at the wall keeps it)."""
    from planner import api   # the layers below (seconds): runs only; the parser imports this module
    from planner.ga import GAConfig

    try:
        loaded = api.load(domain, problem)
    except UnsupportedRequirementError as err:
        return _child_report(RunStatus.UNSUPPORTED, reason=err.render())
    except PlannerError as err:
        return _child_report(RunStatus.ERROR, reason=err.render())
    refusal = api.search_support(loaded)  # PDDL 2.2 features the search lacks yet
    if refusal is not None:
        where = f" (first at {refusal.span.file}:{refusal.span.line})" if refusal.span else ""
        return _child_report(RunStatus.UNSUPPORTED, reason=refusal.message + where)
    config = GAConfig(**{**options, "time_limit": time_limit})
    if loaded.task.num_actions:
        from planner.ga.search.memory import check_memory

        try:
            check_memory(loaded.task, config)   # as `planner solve` does
        except PlannerError as err:
            return _child_report(RunStatus.ERROR, reason=err.render())
    t0 = time.monotonic()
    # anytime: the improvements' times are when a user had a plan (the plan
    # is the same as without, for the same seed and limit)
    first: list[float] = []

    def reported(imp: Any) -> None:
        # a run killed at the wall keeps its last plan, as the IPC takes the
        # last plan a planner wrote by the limit
        first[:1] = first[:1] or [imp.seconds]
        if interim is not None:
            interim(_child_report(RunStatus.SOLVED, imp.seconds, imp.plan,
                                  first_seconds=first[0], final_seconds=imp.seconds))

    outcome = api.solve(loaded, config, seed=seed, anytime=True, started=t0, on_plan=reported)
    seconds = time.monotonic() - t0
    ev = outcome.evolution
    note = f"{ev.generations} generations, stopped by {ev.stop_reason}"
    if outcome.solved:
        first, final = anytime_times(outcome, seconds)
        return _child_report(RunStatus.SOLVED, seconds, outcome.plan, note,
                             first_seconds=first, final_seconds=final)
    return _child_report(RunStatus.UNSOLVED, seconds, None,
                         f"{note}; best plan: {outcome.validation.message}")


def anytime_times(outcome: Any, seconds: float) -> tuple[float, float]:
    """(first, final) of a solved anytime outcome: when its first valid plan
    was validated, and when the plan it answers with (or one as good: the
    final plan is recorded only when it beats the last improvement) was;
    ``seconds`` for both when it recorded none."""
    imps = outcome.improvements
    if not imps:
        return seconds, seconds
    final = outcome.answer.seconds if outcome.answer is not None else imps[-1].seconds
    return imps[0].seconds, final


_UP_STATUS = {
    "SOLVED_SATISFICING": RunStatus.SOLVED, "SOLVED_OPTIMALLY": RunStatus.SOLVED,
    "UNSOLVABLE_PROVEN": RunStatus.UNSOLVED, "UNSOLVABLE_INCOMPLETELY": RunStatus.UNSOLVED,
    "TIMEOUT": RunStatus.TIMEOUT, "MEMOUT": RunStatus.ERROR,
    "INTERNAL_ERROR": RunStatus.ERROR, "UNSUPPORTED_PROBLEM": RunStatus.UNSUPPORTED,
}


def _read_for_engine(env: Any, domain: str, problem: str) -> tuple[Any, Any, str]:
    """The UP problem of the files, whose reading it is, and the UP reader's
    failure ("" when it read them).

    UP's ``PDDLReader`` first (its reading is the one UP users get); when it
    fails, the project's parser, its model built into a UP problem
    (:mod:`planner.compare.upmodel`): the second element is then the
    :class:`~planner.compare.upmodel.UPProblem`, whose names map the plan
    back.  Raises PlannerError when neither can read them (the message says
    both), :class:`UnsupportedRequirementError` for what UP has no form for.
    """
    from unified_planning.io import PDDLReader

    try:
        return PDDLReader(env).parse_problem(domain, problem), None, ""
    except Exception as exc:  # UP's reader raises builtin errors for what it cannot read
        up_error = f"{type(exc).__name__}: {exc}"
    derived = _derived_rule(domain)
    if derived is not None:
        raise UnsupportedRequirementError("unified-planning 1.3 has no derived predicates "
                                          f"(the domain's first :derived rule is at {derived})")
    from planner.compare.upmodel import NotExpressible, problem_from_files

    try:
        built = problem_from_files(domain, problem, env)
    except NotExpressible as err:
        raise UnsupportedRequirementError(
            f"unified-planning cannot read the files ({up_error}) and has no form for "
            f"the project's reading of them: {err}") from err
    except UnsupportedRequirementError as err:
        raise UnsupportedRequirementError(
            f"unified-planning cannot read the files ({up_error}), and the project does "
            f"not support them: {err.render()}") from err
    except PlannerError as err:
        raise PlannerError(f"neither unified-planning ({up_error}) nor the project "
                           f"({err.render()}) can read the files") from err
    return built.problem, built, up_error


def _run_engine(planner: str, domain: str, problem: str, time_limit: float) -> dict[str, Any]:
    import unified_planning as up   # the optional extra
    from unified_planning.shortcuts import OneshotPlanner

    from planner.compare.convert import plan_from_up
    from planner.compare.engine import unsupported_features

    warnings.simplefilter("ignore")  # "X does not support timeout" and the like
    env = up.environment.get_environment()
    env.credits_stream = None
    engine_name, _ = ENGINES[planner]
    try:
        up_problem, built, _ = _read_for_engine(env, domain, problem)
    except UnsupportedRequirementError as err:
        return _child_report(RunStatus.UNSUPPORTED, reason=str(err))
    except PlannerError as err:
        return _child_report(RunStatus.ERROR, reason=str(err))
    reader = "up" if built is None else "planner"
    remarks = "" if built is None else "; ".join(built.remarks)

    def report(status: RunStatus, seconds: float | None = None, plan: Plan | None = None,
               reason: str = "") -> dict[str, Any]:
        out = _child_report(status, seconds, plan, "; ".join(x for x in (reason, remarks) if x))
        return out | {"reader": reader}

    engine_cls = env.factory.engine(engine_name)
    if not engine_cls.supports(up_problem.kind):
        missing = unsupported_features(up_problem.kind, engine_cls.supported_kind())
        return report(RunStatus.UNSUPPORTED,
                      reason="problem kind: " + (", ".join(missing).lower() or "?"))
    t0 = time.monotonic()
    try:
        with OneshotPlanner(name=engine_name) as engine:
            result = engine.solve(up_problem, timeout=time_limit)
    except Exception as exc:  # an engine's crash is a row that still says its reader
        return report(RunStatus.ERROR, time.monotonic() - t0,
                      reason=f"{type(exc).__name__}: {exc}"[:500])
    seconds = time.monotonic() - t0
    status = _UP_STATUS.get(result.status.name, RunStatus.ERROR)
    reason = "" if status is RunStatus.SOLVED else result.status.name.lower()
    logs = " ".join(m.message.strip() for m in result.log_messages or ()).strip()
    if status is not RunStatus.SOLVED and logs:
        reason += ": " + logs[-300:]
    plan = None
    if status is RunStatus.SOLVED:
        try:
            plan = plan_from_up(result.plan)
        except TypeError as exc:
            return report(RunStatus.ERROR, seconds, reason=str(exc))
        if built is not None:
            plan = built.plan_names(plan)   # the original files' names, for both validators
    return report(status, seconds, plan, reason)


def _run_lpg(domain: str, problem: str, time_limit: float, seed: int) -> dict[str, Any]:
    from planner.compare import lpg

    r = lpg.run(domain, problem, time_limit, seed)
    report = _child_report(RunStatus(r.status), r.seconds, r.plan, r.reason)
    if r.tolerance is not None:
        report["tolerance"] = r.tolerance
    return report


def _derived_rule(domain: str) -> str | None:
    """``file:line`` of the domain's first :derived rule, or None (also when
    our parser cannot read the file: then UP's error is the better one)."""
    from planner.pddl import parse_domain_file   # as api in _run_genetic

    try:
        rules = parse_domain_file(domain, check=False).derived
    except PlannerError:
        return None
    if not rules:
        return None
    span = rules[0].span
    return f"{span.file}:{span.line}" if span is not None else domain


def _run_callable(spec: str, domain: str, problem: str, time_limit: float,
                  seed: int) -> dict[str, Any]:
    module_name, _, func_name = spec.partition(":")
    func = getattr(importlib.import_module(module_name), func_name)
    return dict(func(domain, problem, time_limit, seed))


def _child(argv: list[str]) -> int:
    planner, domain, problem, limit, seed, report_path, options = argv
    time_limit = float(limit)
    try:
        if planner == GENETIC:
            report = _run_genetic(domain, problem, time_limit, int(seed), json.loads(options),
                                  interim=lambda rep: _write_report(report_path, rep))
        elif ":" in planner:
            report = _run_callable(planner, domain, problem, time_limit, int(seed))
        elif planner == "lpg":   # its own program: UP's wrapper refuses what it plans for
            report = _run_lpg(domain, problem, time_limit, int(seed))
        else:
            report = _run_engine(planner, domain, problem, time_limit)
    except Exception as exc:  # one planner's crash is a row of the table, not a traceback
        report = _child_report(RunStatus.ERROR, reason=f"{type(exc).__name__}: {exc}"[:500])
    _write_report(report_path, report)
    return 0


def _write_report(path: str, report: dict[str, Any]) -> None:
    """Write the JSON report atomically: the parent reads a whole one or none."""
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(report, fh)
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(_child(sys.argv[1:]))
