"""The playground's fixtures: one ``planner serve`` started for the session
on a free port (two solve workers, as a small classroom server), and
headless Chromium from Debian's package, driven by Playwright."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from tests.conftest import ROOT

CHROMIUM = Path("/usr/bin/chromium")
#: Chromium's flags here: no sandbox (root), no network of its own
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
#: the first start in a fresh checkout compiles the search's kernel (minutes under load)
START_TIMEOUT = 600.0


def request(base: str, path: str, body: object | None = None, *, raw: bytes | None = None,
            timeout: float = 60.0) -> tuple[int, dict]:
    """(status, JSON answer) of a GET (no body) or POST to the server."""
    data = raw if raw is not None else None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data,
                                 headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as resp:
            return resp.status, json.loads(resp.read())
    except urllib.error.HTTPError as err:
        return err.code, json.loads(err.read())


def solve_events(base: str, job: str, timeout: float = 120.0) -> list[dict]:
    """Every event of a solve, read from its Server-Sent Events stream."""
    out = []
    with urllib.request.urlopen(f"{base}/api/solve/{job}/events", timeout=timeout) as resp:
        for line in resp:
            line = line.decode().strip()
            if line.startswith("data:"):
                out.append(json.loads(line[5:]))
    return out


#: the session server's process id (for the tests of its workers' limits)
STARTED: dict[str, int] = {}


@pytest.fixture(scope="session")
def server() -> str:
    """The base URL of a playground server that lives for the session."""
    pytest.importorskip("starlette")
    pytest.importorskip("uvicorn")
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "planner", "serve", "--port", "0", "--workers", "2",
         "--max-time", "20", "--max-queue", "60"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        line = proc.stdout.readline()
        if "http://" not in line:
            raise RuntimeError(f"planner serve did not start: {line}{proc.stdout.read()}")
        base = line.split()[3].rstrip("/")
        STARTED["pid"] = proc.pid
        # read what it prints on, so that a full pipe never blocks it
        threading.Thread(target=proc.stdout.read, daemon=True).start()
        deadline = time.monotonic() + START_TIMEOUT
        while not request(base, "/api/status")[1]["ready"]:
            if time.monotonic() > deadline or proc.poll() is not None:
                raise RuntimeError("the playground's workers did not start")
            time.sleep(0.3)
        yield base
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="session")
def browser():
    """Headless Chromium (Debian's); skips only when it is not installed."""
    if not CHROMIUM.exists():
        pytest.skip("chromium is not installed (apt-get install chromium)")
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()
