"""Write valid plans for the PDDL 2.2 variants under tests/fixtures/plans/ (run by hand).

    PYTHONPATH=$PWD .venv/bin/python tests/plans/make_pddl22_fixtures.py

The plans come from LPG-td (the binary the up-lpg package ships), which
supports timed initial literals and derived predicates.  LPG writes its
steps closer together than VAL's tolerance (an action starting 0.0003 after
its predecessor ends joins that happening for VAL), so each step k of the
plan in start order is moved 0.01 * k later; a numbered sequential plan is
written as a plain sequence.  Only plans VAL accepts are written.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))

from tests.conftest import ipc_extra, run_val  # noqa: E402

from planner.plans import Plan, format_plan, parse_plan  # noqa: E402

#: variant -> instances
VARIANTS = {
    "ipc-2004/airport-temporal-time-windows-strips": (1, 2, 3),
    "ipc-2004/satellite-complex-time-windows-strips": (1, 2),
    "ipc-2004/umts-temporal-time-windows-strips": (1, 2),
    "ipc-2004/pipesworld-no-tankage-temporal-deadlines-strips": (1, 2),
    "ipc-2004/psr-middle-derived-predicates-strips": (1, 2),
    "ipc-2004/promela-optical-telegraph-derived-predicates-strips": (1,),
}
OUT = HERE.parent / "fixtures" / "plans"
_STEP = re.compile(r"^\s*([\d.]+):\s*(\(.*?\))\s*\[([\d.]+)\]", re.M)


def lpg_plan(domain: Path, problem: Path) -> Plan | None:
    import up_lpg
    exe = Path(up_lpg.__file__).parent / "lpg"
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([str(exe), "-o", str(domain), "-f", str(problem), "-speed",
                        "-out", f"{tmp}/plan", "-cputime", "60"], capture_output=True,
                       text=True, timeout=120)
        sol = Path(f"{tmp}/plan.SOL")
        if not sol.is_file():
            return None
        text = sol.read_text()
    lines = [f"{t}: {a.lower()} [{d}]" for t, a, d in _STEP.findall(text)]
    return parse_plan("\n".join(lines))


def spread(plan: Plan, temporal: bool) -> Plan:
    if not temporal:
        return Plan(tuple(s.__class__(s.name, s.args) for s in plan.steps))
    steps = sorted(plan.steps, key=lambda s: s.start)
    return Plan(tuple(s.__class__(s.name, s.args, start=round(s.start + 0.01 * k, 4),
                                  duration=s.duration) for k, s in enumerate(steps)),
                temporal=True)


def main() -> None:
    for variant, ns in VARIANTS.items():
        temporal = "temporal" in variant or "time" in variant
        for n in ns:
            d, p = ipc_extra(variant, n)
            plan = lpg_plan(d, p)
            if plan is None:
                print(variant, n, "no plan from LPG")
                continue
            text = format_plan(spread(plan, temporal))
            verdict = run_val(d, p, text)
            name = f"{variant.split('/')[1]}-{n}.plan"
            print(variant, n, len(plan.steps), "steps, VAL", verdict.valid, verdict.value)
            if verdict.valid:
                (OUT / name).write_text(text)


if __name__ == "__main__":
    main()
