"""Run ``python -m planner`` as a user does, in a fresh process."""

from __future__ import annotations

import os
import subprocess
import sys

from tests.conftest import ROOT


def planner(*argv: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """``python -m planner ARGV...`` from the project folder, output as text."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "planner", *argv], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT, env=env)


def assert_bad_input(proc: subprocess.CompletedProcess, *texts: str) -> None:
    """Exit status 2, each of ``texts`` in the message, never a traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    for text in texts:
        assert text in proc.stderr, (text, proc.stderr)
