"""Real IPC files accepted since issue 11: the genetic planner's plans for them
pass VAL, and a refusal at solve time names the action's place in the file.

schedule and airport (ADL) were refused at solve time before: their resets,
``(when p (not p))`` over every surface or segment, needed more than 64
variants; they now need one (:mod:`planner.grounding.conditional`).

Small seeded runs (population 60, 80 generations) that solve instance 1 of
these variants; skipped when ../shared/ipc-extra or VAL is absent.
"""

from __future__ import annotations

from textwrap import dedent

import pytest

from planner import api
from planner.ga import GAConfig
from planner.grounding.conditional import TooManyVariants
from planner.plans.planfile import format_plan
from tests.conftest import ipc_extra

SOLVED = [
    "ipc-2006/storage-propositional",                        # type declared twice
    "ipc-2008/crew-planning-temporal-satisficing-strips",    # undeclared parent, temporal
    "ipc-2000/logistics-strips-untyped",                     # (in ?obj ?obj)
    "ipc-2000/schedule-adl-typed",          # resets: more than 64 variants before
    "ipc-2004/airport-nontemporal-adl",     # resets: more than 64 variants before
]


@pytest.mark.parametrize("variant", SOLVED, ids=[v.split("/")[1] for v in SOLVED])
def test_plans_for_accepted_files_pass_val(variant, val):
    d, p = ipc_extra(variant)
    outcome = api.solve(api.load(d, p), GAConfig(population=60, generations=80), seed=0)
    assert outcome.solved, outcome.validation.message
    verdict = val(d, p, format_plan(outcome.plan))
    assert verdict.valid, verdict.output


def test_too_many_variants_names_the_action_in_the_file(tmp_path):
    d, p = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    d.write_text(dedent("""\
        (define (domain bag)
          (:requirements :typing :conditional-effects)
          (:types item)
          (:predicates (in ?i - item) (moved ?i - item) (went))
          (:action go
            :parameters ()
            :effect (and (went) (forall (?i - item) (when (in ?i) (moved ?i)))))
          (:action put :parameters (?i - item) :effect (in ?i)))
        """))
    items = " ".join(f"i{k}" for k in range(7))  # 2**7 = 128 variants
    p.write_text(f"(define (problem p) (:domain bag) (:objects {items} - item)\n"
                 "  (:init) (:goal (went)))\n")
    with pytest.raises(TooManyVariants) as info:
        api.solve(api.load(d, p), GAConfig(population=4, generations=1), seed=0)
    err = info.value
    assert (err.span.file, err.span.line, err.span.column) == (str(d), 5, 3)
    assert err.context == ("action 'go'",)
    assert str(err).startswith(f"{d}:5:3: action (go) has too many conditional effects")
