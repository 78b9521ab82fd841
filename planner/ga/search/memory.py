"""How much memory a run of the genetic planner needs, known before it starts.

A population too large for the machine does not fail at once: it runs for
a minute and is then killed by the kernel.  :func:`estimate_bytes` counts
what :func:`planner.ga.search.algorithm.evolve` holds per individual at the peak of
a generation, from the arrays it allocates:

- genes: ``int32[P, W]`` (W = the chromosome width); a generation holds
  about :data:`GENE_COPIES` arrays of that size at once (the population,
  the two parent groups, the crossover children and their concatenation,
  the copies each mutation returns, the comparison with the parents, the
  next population and its resized copy);
- fitness rows (:class:`planner.ga.sim.fitness.Fitness`): cost, penalty,
  makespan, agent time, energy (float64), feasible (bool), 12 counts and
  4 failure fields (int32), two bool[F] states and float64[n_agents] agent
  ends; :data:`FITNESS_COPIES` are alive (the population's, the parents'
  taken for the children, the new one built from both);
- selection and the weighing of eq. 5: :data:`SCRATCH_FLOATS` float64
  temporaries per individual (ranks, argsorts, cost terms).

W is the initial width (the longest start chromosome + the inactive genes);
chromosomes may grow during a run.  ``bench/bench_memory.py`` checks the
figure against the measured peak RSS (docs/tuning.md#memory-estimate).

A population that fits may still be too slow to finish, so the time of a
generation is estimated too (:func:`estimate_seconds`): a large
population's generation is bound by walking those arrays, so it takes
about :data:`SECONDS_PER_BYTE` per byte of the estimate (the larger of
the two figures measured, docs/tuning.md#memory-estimate).  At the default
population the kernel's walks weigh more, but
such generations are short anyway.  :func:`cost_note` says it before a
run whose generation would take long.
"""

from __future__ import annotations

import os

from planner.errors import OptionError
from planner.ga.config import GAConfig
from planner.ga.encoding import build_encoding
from planner.ga.search.step import initial_length
from planner.ga.sim.kernel import N_COUNTS
from planner.grounding.task import GroundTask

#: int32[P, W] gene arrays alive at once at a generation's peak
GENE_COPIES = 10
#: Fitness objects of P rows alive at once
FITNESS_COPIES = 3
#: float64 temporaries per individual in selection and eq. 5
SCRATCH_FLOATS = 16
#: seconds of processor time a generation takes per byte of its estimate (module docstring)
SECONDS_PER_BYTE = 8e-9
#: a generation estimated at more than this many seconds is announced (cost_note)
SLOW_GENERATION = 10.0


def fitness_row_bytes(facts: int, agents: int) -> int:
    """Bytes of one individual's row of a :class:`~planner.ga.sim.fitness.Fitness`."""
    return 5 * 8 + 1 + 4 * N_COUNTS + 4 * 4 + 2 * facts + 8 * agents


def estimate_bytes(population: int, width: int, facts: int, agents: int) -> int:
    """Peak bytes a generation of ``population`` individuals of ``width``
    genes needs (see the module docstring), over what the task itself takes."""
    per_individual = (GENE_COPIES * 4 * width + FITNESS_COPIES * fitness_row_bytes(facts, agents)
                      + SCRATCH_FLOATS * 8)
    return population * per_individual


def initial_width(task: GroundTask, config: GAConfig) -> tuple[int, int]:
    """(chromosome width at the start, number of agents) of a run on ``task``."""
    enc = build_encoding(task, config.agent_type)
    return initial_length(task, enc, config) + config.inactive_genes, enc.n_agents


def available_bytes() -> int | None:
    """Memory the system can give a new allocation now (Linux MemAvailable),
    else the physical memory; None when neither is known."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _size(n: float) -> str:
    for unit in ("bytes", "KB", "MB", "GB", "TB"):
        if n < 1024 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError  # pragma: no cover


def check_memory(task: GroundTask, config: GAConfig, available: int | None = None,
                 workers: int = 1) -> int:
    """The estimate for ``config`` on ``task`` (for ``workers`` runs at once,
    as an experiment's worker processes do); :class:`OptionError` when it
    exceeds the memory available (``available`` bytes, default
    :func:`available_bytes`)."""
    width, agents = initial_width(task, config)
    need = workers * estimate_bytes(config.population, width, task.num_facts, agents)
    have = available_bytes() if available is None else available
    if have is not None and need > have:
        fits = config.population * have // need
        fits = max(2, int(float(f"{fits:.2g}")))   # two significant digits
        runs = f" ({workers} runs at once)" if workers > 1 else ""
        raise OptionError(
            f"population {config.population} needs at least {_size(need)} of memory"
            f"{runs} ({width} genes a chromosome, {task.num_facts} facts), but "
            f"{_size(have)} is available",
            hint=f"use --population {fits} or fewer"
            + (", or fewer workers" if workers > 1 else ""))
    return need


def estimate_seconds(need: int) -> float:
    """Seconds of processor time a generation whose arrays take ``need``
    bytes (:func:`estimate_bytes`) takes, about (one core, unloaded)."""
    return need * SECONDS_PER_BYTE


def _duration(seconds: float) -> str:
    for unit, size in (("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.2g} {unit}"
    return f"{seconds:.2g} s"


def cost_note(config: GAConfig, need: int) -> str | None:
    """What a run of ``config`` will cost, in words, when one generation of
    ``need`` bytes (:func:`check_memory`'s estimate) is estimated at more
    than :data:`SLOW_GENERATION` seconds (else None): the memory, a
    generation's time and the generations'."""
    per = estimate_seconds(need)
    if per <= SLOW_GENERATION:
        return None
    total = _duration(per * max(1, config.generations))
    return (f"population {config.population} needs about {_size(need)} of memory and about "
            f"{_duration(per)} of processor time a generation ({total} "
            f"for {config.generations} generations; estimated from the arrays a generation "
            "walks)")
