"""The examples menu: every problem the project ships (``problems/``), each
with the domain it names, and every domain that has no problem of its own;
the Sussman anomaly first, since it is where a class starts.

The files are read once, when the server starts, from the project's own
folders: the names in the menu are the only way a page reaches them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

#: the project's checkout (the domains and problems beside the package)
ROOT = Path(__file__).resolve().parents[2]
#: the example listed first
FIRST = "blocksworld/p01"

_NAME = re.compile(r"\(\s*define\s*\(\s*(?:domain|problem)\s+([^\s()]+)", re.I)
_DOMAIN_REF = re.compile(r"\(\s*:domain\s+([^\s()]+)", re.I)


@dataclass(frozen=True)
class Example:
    """One entry of the menu: its key, title, and the editors' texts."""

    key: str
    title: str
    domain: str
    problem: str
    plan: str = ""


def _describe(text: str) -> str:
    """The file's first comment line (the shipped files open with one)."""
    for line in text.splitlines():
        line = line.strip()
        if line.startswith(";"):
            return line.lstrip("; ").strip()
        if line:
            break
    return ""


def load_examples(root: Path = ROOT) -> list[Example]:
    """The menu, read from ``root``'s domains/ and problems/ (empty when the
    package runs without its checkout)."""
    domains: dict[str, tuple[Path, str]] = {}
    for path in sorted((root / "domains").glob("*.pddl")):
        text = path.read_text(encoding="utf-8")
        m = _NAME.search(text)
        if m:
            domains[m.group(1).lower()] = (path, text)
    out: list[Example] = []
    used: set[str] = set()
    for path in sorted((root / "problems").glob("*/*.pddl")):
        text = path.read_text(encoding="utf-8")
        m = _DOMAIN_REF.search(text)
        if not m or m.group(1).lower() not in domains:
            continue
        dname = m.group(1).lower()
        used.add(dname)
        plan_path = path.with_suffix(".plan")
        plan = plan_path.read_text(encoding="utf-8") if plan_path.exists() else ""
        key = f"{path.parent.name}/{path.stem}"
        about = _describe(text)
        title = f"{key} ({domains[dname][0].name})" + (f": {about}" if about else "")
        out.append(Example(key, title, domains[dname][1], text, plan))
    for dname, (path, text) in domains.items():
        if dname not in used:
            out.append(Example(f"domains/{path.stem}", f"{path.name} (domain only, no problem)",
                               text, ""))
    out.sort(key=lambda e: e.key != FIRST)   # stable: the rest keep their order
    return out


#: what a worker solves before its first job: a STRIPS, a durative and a
#: PDDL 2.2 task, so that each kind of kernel is compiled (or loaded from
#: numba's cache) before a student waits on it
WARM_UP = ("blocksworld/p01", "underwater/one-auv", "underwater/case-study-windows")


def warm_up() -> None:
    """Solve each of :data:`WARM_UP` briefly (a worker does, before it
    says it is ready)."""
    from planner.serve.solving import run_solve

    for ex in load_examples():
        if ex.key in WARM_UP:
            run_solve(ex.domain, ex.problem, time_limit=0.5, seed=0, emit=lambda _: None,
                      should_stop=lambda: False)
