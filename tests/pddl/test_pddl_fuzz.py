"""Mutated PDDL never escapes as anything but a PlannerError.

Real users' files are broken in every way a keyboard allows; whatever the
text, the parser must answer with one of our errors (which the command line
renders), never with a lark or built-in exception.
"""

from __future__ import annotations

import re

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planner.errors import PlannerError
from planner.pddl import parse_domain, parse_problem
from tests.conftest import ROOT
from tests.pddl.pddl_cases import DURATIVE, DURATIVE_PROBLEM

BLOCKS = (ROOT / "domains" / "blocksworld.pddl").read_text()
BLOCKS_P = (ROOT / "problems" / "blocksworld" / "p02.pddl").read_text()
BASES = [("domain", BLOCKS, None), ("problem", BLOCKS_P, parse_domain(BLOCKS)),
         ("domain", DURATIVE, None), ("problem", DURATIVE_PROBLEM, parse_domain(DURATIVE))]
ALPHABET = "()?-:;=<>+*/#. \n\tabz09" + "éλ\x00"
TOKEN = re.compile(r"\(|\)|[^\s()]+")


@st.composite
def mutated(draw):
    kind, text, domain = draw(st.sampled_from(BASES))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["del-char", "ins-char", "dup-chars", "del-token",
                                   "dup-token", "swap-tokens"]))
        n = len(text)
        if op == "del-char" and n:
            i = draw(st.integers(0, n - 1))
            text = text[:i] + text[i + 1:]
        elif op == "ins-char":
            i = draw(st.integers(0, n))
            text = text[:i] + draw(st.sampled_from(ALPHABET)) + text[i:]
        elif op == "dup-chars" and n:
            i = draw(st.integers(0, n - 1))
            j = draw(st.integers(i, min(n, i + 30)))
            text = text[:j] + text[i:j] + text[j:]
        else:
            toks = list(TOKEN.finditer(text))
            if not toks:
                continue
            a = toks[draw(st.integers(0, len(toks) - 1))]
            if op == "del-token":
                text = text[:a.start()] + text[a.end():]
            elif op == "dup-token":
                text = text[:a.end()] + " " + a.group() + text[a.end():]
            else:
                b = toks[draw(st.integers(0, len(toks) - 1))]
                if a.start() > b.start():
                    a, b = b, a
                if a.end() <= b.start():
                    text = (text[:a.start()] + b.group() + text[a.end():b.start()] + a.group()
                            + text[b.end():])
    return kind, text, domain


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_pddl_raises_only_planner_errors(case):
    kind, text, domain = case
    try:
        if kind == "domain":
            parse_domain(text, "fuzz.pddl")
        else:
            parse_problem(text, "fuzz.pddl", domain=domain)
    except PlannerError as err:
        str(err)
        err.render()  # rendering must not fail either
