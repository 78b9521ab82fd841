"""Whether the search kernels must compile first: numba's cache is read, not guessed."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from planner import api
from planner.ga import GAConfig
from planner.ga.sim import kernel
from tests.conftest import ROOT

BW = (str(ROOT / "domains" / "blocksworld.pddl"),
      str(ROOT / "problems" / "blocksworld" / "p01.pddl"))


def test_in_cache_once_a_search_has_run():
    # the search compiles both kernels (or loads them): either way numba's cache holds them
    api.solve(api.load(*BW), GAConfig(population=10, generations=3), seed=0)
    assert kernel.evaluate_rows.signatures and kernel.insert_achievers.signatures
    assert kernel.in_cache()


def test_an_empty_cache_means_compiling(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path),
               PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c",
                          "from planner.ga.sim import kernel; print(kernel.in_cache())"],
                         env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_scipy_still_imports_after_the_kernel_hid_its_blas():
    # the kernel loads numba without scipy's BLAS (a second of every start);
    # scipy itself, which the comparison engines use, must be untouched
    pytest.importorskip("scipy")
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    code = ("import planner.ga.sim.kernel, numpy as np, scipy.linalg\n"
            "print(scipy.linalg.solve(np.eye(2), np.ones(2)).tolist())")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "[1.0, 1.0]"
