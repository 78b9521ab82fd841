"""Conditional effects compiled into variants: same sequential semantics."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from planner.api import load
from planner.errors import GroundingError
from planner.grounding import semantics
from planner.grounding.conditional import (
    has_conditional_effects,
    split_conditional_effects,
)
from planner.grounding.semantics import NUMERIC_TOLERANCE, State
from planner.grounding.task import (
    Condition,
    ConditionalEffect,
    Effect,
    GroundAction,
    GroundTask,
    LinearExpr,
    NumericCondition,
    NumericEffect,
)

ROOT = Path(__file__).resolve().parents[2]
BRIEFCASE = ROOT / "domains" / "briefcase.pddl"


def ids(*xs: int) -> np.ndarray:
    return np.array(xs, dtype=np.int32)


def cond(pos=(), neg=(), numeric=()) -> Condition:
    return Condition(ids(*pos), ids(*neg), tuple(numeric))


def num(fluent: int, op: str, const: float) -> NumericCondition:
    """``x[fluent] op const``"""
    return NumericCondition(LinearExpr(ids(fluent), np.array([1.0]), -const), op,
                            f"({op} x{fluent} {const})")


def when(*alternatives: Condition, add=(), delete=(), numeric=()) -> ConditionalEffect:
    return ConditionalEffect(tuple(alternatives), Effect(ids(*add), ids(*delete), tuple(numeric)))


_NONE, _NOTHING = Condition(), Effect()


def action(name: str, start: Condition, effect: Effect, *, end: Condition = _NONE,
           end_effect: Effect = _NOTHING, durative: bool = False) -> GroundAction:
    return GroundAction(name, (), 0, durative, start, Condition(), end, effect, end_effect)


def task_of(actions: list[GroundAction], F: int = 6, N: int = 2) -> GroundTask:
    return GroundTask(
        domain_name="d", problem_name="p",
        facts=tuple((f"f{i}", ()) for i in range(F)),
        fluents=tuple((f"x{i}", ()) for i in range(N)),
        init=np.zeros(F, dtype=bool), init_values=np.zeros(N),
        goal=(Condition(),), actions=tuple(actions), objects=(), schemas=("a",),
        schema_parameters=((),), durative=any(a.durative for a in actions))


def random_states(rng: np.random.Generator, F: int, N: int, n: int,
                  levels=(0.0, 1.0, 2.0, 3.0)) -> list[State]:
    """Random facts; values on a small grid (and a hair off it, inside and
    outside the tolerance) so that equalities and boundaries are hit."""
    out = []
    jitter = np.array([0.0, 0.0, NUMERIC_TOLERANCE / 2, -NUMERIC_TOLERANCE / 2,
                       3 * NUMERIC_TOLERANCE, -3 * NUMERIC_TOLERANCE])
    for _ in range(n):
        facts = rng.random(F) < 0.5
        values = rng.choice(levels, N) + rng.choice(jitter, N)
        out.append(State(facts, values))
    return out


def same(a: State, b: State) -> bool:
    return bool(np.array_equal(a.facts, b.facts)) and bool(
        np.array_equal(a.values, b.values, equal_nan=True))


def check_equivalent(task: GroundTask, split: GroundTask, states: list[State]) -> int:
    """For every action and state: the original applies iff exactly one
    variant of the split task does (never two), and both give one state.
    Returns how many (action, state) pairs were applicable."""
    assert not has_conditional_effects(split)
    index = split.action_index()
    applicable = 0
    for a in task.actions:
        variants = [split.actions[i] for i in index[(a.name, a.args)]]
        for s in states:
            ok = semantics.holds(a.start, s)
            hits = [v for v in variants if semantics.holds(v.start, s)]
            if a.durative:
                # each time point on its own: the variants that hold there
                # share one (start or end) choice and give the original's state
                for part, eff in (("start", "start_effect"), ("end", "end_effect")):
                    want_ok = semantics.holds(getattr(a, part), s)
                    hit = [v for v in variants if semantics.holds(getattr(v, part), s)]
                    assert want_ok == bool(hit)
                    assert len({str(getattr(v, part).pos) + str(getattr(v, part).neg)
                                for v in hit}) <= 1
                    if want_ok:
                        want = semantics.apply(getattr(a, eff), s)
                        assert all(same(want, semantics.apply(getattr(v, eff), s)) for v in hit)
                applicable += ok
                continue
            if not ok:
                assert hits == [], f"{a.label}: a variant applies where the action does not"
                continue
            applicable += 1
            assert len(hits) == 1, f"{a.label}: {len(hits)} variants apply"
            assert same(semantics.apply(a.start_effect, s), semantics.apply(hits[0].start_effect, s))
    return applicable


# ----------------------------------------------------------------- hand-built
def test_no_conditional_effects_returns_the_same_task():
    t = task_of([action("a", cond(pos=[0]), Effect(ids(1), ids(0)))])
    assert split_conditional_effects(t) is t


def test_one_when_gives_a_firing_and_a_silent_variant():
    a = action("a", cond(pos=[0]), Effect(ids(1), conditional=(when(cond(pos=[2]), add=[3]),)))
    s = split_conditional_effects(task_of([a]))
    assert [(v.start.pos.tolist(), v.start.neg.tolist(), v.start_effect.add.tolist())
            for v in s.actions] == [([0, 2], [], [1, 3]), ([0], [2], [1])]
    assert all(v.name == "a" and not v.start_effect.conditional for v in s.actions)


def test_contradictory_variants_are_dropped():
    # the base condition requires f2: the silent variant (not f2) cannot apply
    a = action("a", cond(pos=[0, 2]), Effect(conditional=(when(cond(pos=[2]), add=[3]),)))
    s = split_conditional_effects(task_of([a]))
    assert len(s.actions) == 1 and s.actions[0].start_effect.add.tolist() == [3]


def test_negation_of_a_conjunction_is_disjoint():
    # not (f1 and f2 and not f3) = (not f1) | (f1 and not f2) | (f1 and f2 and f3)
    a = action("a", Condition(), Effect(conditional=(when(cond(pos=[1, 2], neg=[3]), add=[4]),)))
    s = split_conditional_effects(task_of([a]))
    silent = [(v.start.pos.tolist(), v.start.neg.tolist()) for v in s.actions
              if not len(v.start_effect.add)]
    assert silent == [([], [1]), ([1], [2]), ([1, 2, 3], [])]


@pytest.mark.parametrize("op", [">=", ">", "<=", "<", "="])
def test_numeric_complements_match_compare_and_its_tolerance(op):
    a = action("a", Condition(), Effect(conditional=(when(cond(numeric=[num(0, op, 1.0)]),
                                                          add=[1]),)))
    t = task_of([a])
    s = split_conditional_effects(t)
    grid = [1.0 + d for d in (0.0, NUMERIC_TOLERANCE / 2, -NUMERIC_TOLERANCE / 2,
                               2 * NUMERIC_TOLERANCE, -2 * NUMERIC_TOLERANCE, 1.0, -1.0)]
    states = [State(np.zeros(6, dtype=bool), np.array([x, 0.0])) for x in grid]
    assert check_equivalent(t, s, states) == len(states)


def test_random_hand_built_actions_keep_their_semantics():
    rng = np.random.default_rng(0)
    F, N = 6, 2
    acts = []
    for k in range(30):
        def rc(n_lits: int) -> Condition:
            facts = rng.choice(F, n_lits, replace=False)
            split = int(rng.integers(0, n_lits + 1))
            numeric = [num(int(rng.integers(N)), str(rng.choice([">=", ">", "<=", "<", "="])),
                           float(rng.integers(0, 4)))
                       for _ in range(int(rng.integers(0, 2)))]
            return cond(sorted(facts[:split]), sorted(facts[split:]), numeric)
        whens = []
        for _ in range(int(rng.integers(1, 4))):
            alts = [rc(int(rng.integers(0, 3))) for _ in range(int(rng.integers(1, 3)))]
            whens.append(when(*alts, add=rng.choice(F, 1).tolist(), delete=rng.choice(F, 1).tolist(),
                              numeric=[NumericEffect(int(rng.integers(N)), "increase",
                                                     LinearExpr(const=float(rng.integers(1, 3))))]))
        base = rc(int(rng.integers(0, 2)))
        acts.append(replace(action("a", base, Effect(ids(int(rng.integers(F))), conditional=tuple(whens))),
                            args=(f"o{k}",)))
    t = task_of(acts, F, N)
    s = split_conditional_effects(t)
    assert check_equivalent(t, s, random_states(rng, F, N, 150)) > 0


def test_durative_end_conditions_go_to_the_end():
    a = action("d", cond(pos=[0]), Effect(add=ids(1)), durative=True, end=cond(pos=[1]),
               end_effect=Effect(delete=ids(1), conditional=(when(cond(pos=[2]), add=[3]),)))
    t = task_of([a])
    s = split_conditional_effects(t)
    assert [(v.start.pos.tolist(), v.end.pos.tolist(), v.end.neg.tolist(),
             v.end_effect.add.tolist()) for v in s.actions] == [([0], [1, 2], [], [3]),
                                                                ([0], [1], [2], [])]
    rng = np.random.default_rng(1)
    check_equivalent(t, s, random_states(rng, 6, 2, 64))


def test_variant_limit_names_the_action():
    whens = tuple(when(cond(pos=[i]), add=[5]) for i in range(4))  # 2**4 = 16 variants
    a = replace(action("carry", Condition(), Effect(conditional=whens)), args=("box",))
    t = task_of([a])
    assert len(split_conditional_effects(t, max_variants=16).actions) == 16
    with pytest.raises(GroundingError, match=r"\(carry box\) has too many conditional effects "
                                             r"for the genetic planner"):
        split_conditional_effects(t, max_variants=15)


def test_the_input_task_is_unchanged_and_the_output_is_deterministic():
    a = action("a", Condition(), Effect(conditional=(when(cond(pos=[1]), add=[2]),
                                                     when(cond(neg=[3]), delete=[4]))))
    t = task_of([a])
    one, two = split_conditional_effects(t), split_conditional_effects(t)
    assert t.actions == (a,)
    assert [(v.start.pos.tolist(), v.start.neg.tolist()) for v in one.actions] == \
        [(v.start.pos.tolist(), v.start.neg.tolist()) for v in two.actions]


# ----------------------------------------------------------------- briefcase
@pytest.mark.parametrize("problem", ["p01", "p02"])
def test_briefcase_split_has_the_same_semantics(problem):
    task = load(BRIEFCASE, ROOT / "problems" / "briefcase" / f"{problem}.pddl").task
    assert has_conditional_effects(task)
    split = split_conditional_effects(task)
    rng = np.random.default_rng(2)
    states = random_states(rng, task.num_facts, task.num_fluents, 300)
    assert check_equivalent(task, split, states) > 0
    # a move with k portables has 2**k variants, one per content of the case
    k = sum(1 for _, types in task.objects if "portable" in types)
    moves = [v for v in split.actions if v.name == "move"]
    n_moves = len({(v.name, v.args) for v in moves})
    assert len(moves) == n_moves * 2 ** k


# ------------------------------------------------------------------ resets
def all_states(F: int, N: int = 2) -> list[State]:
    return [State(np.array([(k >> i) & 1 == 1 for i in range(F)]), np.zeros(N))
            for k in range(2 ** F)]


def test_resets_need_no_variants():
    # (when p (not p)) is a plain delete; (when (not p) p) a plain add when
    # nothing else deletes p: an IPC idiom (schedule, airport) that would
    # otherwise double the variants once per reset
    a = action("a", cond(pos=[0]), Effect(ids(1), conditional=(
        when(cond(pos=[2]), delete=[2]), when(cond(neg=[3]), add=[3]),
        when(cond(pos=[1]), delete=[1]), when(cond(pos=[4]), add=[5]))))
    t = task_of([a])
    s = split_conditional_effects(t)
    assert [(v.start_effect.add.tolist(), v.start_effect.delete.tolist()) for v in s.actions] \
        == [([1, 3, 5], [1, 2]), ([1, 3], [1, 2])]
    assert check_equivalent(t, s, all_states(6)) == 32


def test_an_add_reset_that_is_also_deleted_keeps_its_variants():
    a = action("a", Condition(), Effect(delete=ids(3), conditional=(
        when(cond(neg=[3]), add=[3]),)))
    t = task_of([a])
    s = split_conditional_effects(t)
    assert len(s.actions) == 2
    assert check_equivalent(t, s, all_states(6)) == 64


@pytest.mark.parametrize("variant", ["ipc-2000/schedule-adl-typed",
                                     "ipc-2004/airport-nontemporal-adl"])
def test_real_resets_give_one_variant_per_action(variant):
    from tests.conftest import ipc_extra

    task = load(*ipc_extra(variant)).task
    assert has_conditional_effects(task)
    split = split_conditional_effects(task)  # refused before: more than 64 variants
    assert len(split.actions) == len(task.actions)
    rng = np.random.default_rng(3)
    states = random_states(rng, task.num_facts, task.num_fluents, 200)
    check_equivalent(task, split, states)
