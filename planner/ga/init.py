"""The initial population: completely random, as the paper's (feasibility is
not required; the fitness sorts it out)."""

from __future__ import annotations

import numpy as np

from planner.ga.encoding import Encoding


def random_genes(enc: Encoding, shape: tuple[int, ...], *, rng: np.random.Generator,
                 agent_gene_rate: float) -> np.ndarray:
    """Random active genes: an agent gene with probability ``agent_gene_rate``
    (uniform over agents), else a task gene (uniform over tasks)."""
    agent = rng.random(shape) < agent_gene_rate if enc.n_tasks else np.ones(shape, bool)
    a = rng.integers(0, enc.n_agents, size=shape)
    t = rng.integers(0, max(enc.n_tasks, 1), size=shape)
    return np.where(agent, enc.agent_gene(a), enc.task_gene(t)).astype(np.int32)


def init_random(enc: Encoding, n: int, active: int, inactive: int, *,
                rng: np.random.Generator, agent_gene_rate: float = 0.15) -> np.ndarray:
    """A random population int32[n, active + inactive].

    Each gene is inactive with probability ``inactive / (active + inactive)``
    and otherwise a random agent or task gene, so a chromosome has about
    ``active`` active genes spread among dummies (the paper's Fig. 1).
    """
    L = max(active + inactive, 1)
    genes = random_genes(enc, (n, L), rng=rng, agent_gene_rate=agent_gene_rate)
    dummy = rng.random((n, L)) < inactive / L
    return np.where(dummy, 0, genes).astype(np.int32)
