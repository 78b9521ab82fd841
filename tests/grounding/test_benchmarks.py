"""Grounding the IPC benchmarks: counts checked by hand, statics, numbers,
durations, determinism across hash seeds, and every instance grounds."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from tests.conftest import BENCHMARKS, benchmark_domains, instance
from planner.grounding import ground
from planner.grounding import semantics as S
from planner.pddl import load


def grounded(domain: str, n: int):
    d, p = instance(domain, n)
    dom, prob = load(d, p)
    return dom, prob, ground(dom, prob)


def test_gripper_instance1_counts():
    _, _, task = grounded("gripper", 1)
    by_schema: dict[str, int] = {}
    for a in task.actions:
        by_schema[a.name] = by_schema.get(a.name, 0) + 1
    # 2 rooms x 2 rooms moves; 4 balls x 2 rooms x 2 grippers picks and drops
    assert by_schema == {"move": 4, "pick": 16, "drop": 16}
    # at-robby 2, at 8, free 2, carry 8; room/ball/gripper are static
    assert task.num_facts == 20
    assert {p for p, _ in task.facts} == {"at-robby", "at", "free", "carry"}


def test_blocks_instance1_plan_from_the_parser():
    _, _, task = grounded("blocks", 1)
    assert task.num_actions == 40 and task.num_facts == 29
    index = task.action_index()
    state = S.State(task.init.copy(), task.init_values.copy())
    for step in ["pick-up b", "stack b a", "pick-up c", "stack c b", "pick-up d",
                 "stack d c"]:
        name, *args = step.split()
        (i,) = index[(name, tuple(args))]
        assert S.holds(task.actions[i].start, state)
        state = S.apply(task.actions[i].start_effect, state)
    assert S.holds_any(task.goal, state)


def test_satellite_statics_are_folded():
    _, prob, task = grounded("satellite", 3)
    preds = {p for p, _ in task.facts}
    assert not preds & {"on_board", "supports", "calibration_target"}
    assert preds <= {"pointing", "power_avail", "power_on", "calibrated", "have_image"}
    # take_image only for instruments on board that support the mode
    statics = set(task.static_facts)
    for a in task.actions:
        if a.name == "take_image":
            s, d, i, m = a.args
            assert f"(on_board {i} {s})" in statics and f"(supports {i} {m})" in statics
        if a.name == "turn_to":
            assert a.args[1] != a.args[2]


def test_satellite_numeric_turn_to_is_linear():
    _, _, task = grounded("satellite-numeric", 1)
    a = next(a for a in task.actions if a.label == "(turn_to satellite0 groundstation1 star0)")
    (c,) = a.start.numeric
    fuel = task.fluents.index(("fuel", ("satellite0",)))
    assert c.op == ">=" and c.expr.index.tolist() == [fuel] and c.expr.coef.tolist() == [1.0]
    # the domain reads (slew_time ?d_new ?d_prev): groundstation1 -> star0 is 18.17
    assert c.expr.const == pytest.approx(-18.17)
    assert c.text == "(>= (fuel satellite0) 18.17)"
    dec = next(e for e in a.start_effect.numeric if e.op == "decrease")
    assert dec.fluent == fuel and dec.value.const == pytest.approx(18.17)
    assert task.metric.text == "(minimize (fuel-used))"
    assert not {f for f, _ in task.fluents} & {"slew_time", "data"}


def test_satellite_time_durations_come_from_static_functions():
    _, _, task = grounded("satellite-time", 1)
    a = next(a for a in task.actions if a.label == "(turn_to satellite0 groundstation1 star0)")
    (dc,) = a.duration
    # (slew_time ?d_prev ?d_new) = (slew_time star0 groundstation1)
    assert dc.op == "=" and dc.value.is_constant() and dc.value.const == pytest.approx(18.17)
    assert task.durative and task.num_fluents == 0
    c = next(a for a in task.actions if a.name == "calibrate")
    assert c.duration[0].value.is_constant() and c.duration[0].value.const > 0


_DUMP = r"""
import json, sys
import numpy as np
from planner.pddl import load
from planner.grounding import ground
t = ground(*load(sys.argv[1], sys.argv[2]))
def arr(a): return [a.dtype.str, a.tolist()]
def cond(c): return [arr(c.pos), arr(c.neg), [[arr(n.expr.index), arr(n.expr.coef), n.expr.const, n.op, n.text] for n in c.numeric]]
def eff(e): return [arr(e.add), arr(e.delete), [[n.fluent, n.op, arr(n.value.index), arr(n.value.coef), n.value.const] for n in e.numeric], [[[cond(c) for c in ce.condition], eff(ce.effect)] for ce in e.conditional]]
out = {"facts": t.facts, "fluents": t.fluents, "objects": t.objects, "init": arr(t.init),
       "values": arr(t.init_values), "goal": [cond(c) for c in t.goal],
       "actions": [[a.name, a.args, a.schema, cond(a.start), cond(a.overall), cond(a.end),
                    eff(a.start_effect), eff(a.end_effect),
                    [[d.op, arr(d.value.index), d.value.const] for d in a.duration]] for a in t.actions]}
print(json.dumps(out, default=str))
"""


@pytest.mark.parametrize("domain,n", [("satellite-numeric", 4), ("logistics", 5)])
def test_indices_do_not_depend_on_the_hash_seed(domain, n):
    d, p = instance(domain, n)
    outs = []
    for seed in ("1", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        res = subprocess.run([sys.executable, "-c", _DUMP, str(d), str(p)], env=env,
                             capture_output=True, text=True, check=True)
        outs.append(res.stdout)
    assert outs[0] == outs[1]
    # and in this process the arrays agree with the subprocess' ones
    task = ground(*load(d, p))
    dumped = json.loads(outs[0])
    assert np.array_equal(task.init, np.array(dumped["init"][1], dtype=bool))
    assert [[p, list(a)] for p, a in task.facts] == dumped["facts"]
    assert [[a.name, list(a.args)] for a in task.actions] == [x[:2] for x in dumped["actions"]]


_BIG = {("satellite", 20), ("satellite-numeric", 20), ("satellite-time", 20),
        ("satellite-time-simple", 20), ("satellite-numeric", 19), ("satellite", 19)}


def _all_instances():
    out = []
    for dom in benchmark_domains():
        folder = BENCHMARKS / dom / "instances"
        for p in sorted(folder.glob("instance-*.pddl")):
            n = int(p.stem.split("-")[1])
            marks = [pytest.mark.slow] if (dom, n) in _BIG else []
            out.append(pytest.param(dom, n, marks=marks, id=f"{dom}-{n}"))
    return out


@pytest.mark.parametrize("domain,n", _all_instances())
def test_every_benchmark_instance_grounds(domain, n):
    dom, prob, task = grounded(domain, n)
    assert task.num_actions > 0
    assert task.init.shape == (task.num_facts,) and task.init.dtype == bool
    assert task.init_values.shape == (task.num_fluents,)
    assert len(task.goal) == 1 and len(task.goal[0].pos) > 0
    F = task.num_facts
    for a in task.actions[:: max(1, task.num_actions // 200)]:
        for arr in (a.start.pos, a.start.neg, a.overall.pos, a.end.pos,
                    a.start_effect.add, a.start_effect.delete, a.end_effect.add):
            assert arr.dtype == np.int32 and (arr.size == 0 or (arr.min() >= 0 and arr.max() < F))
    assert [a.label for a in task.actions] == sorted(a.label for a in task.actions)


_SAT_PLAN = """(switch_on instrument0 satellite0)
(turn_to satellite0 groundstation2 phenomenon6)
(calibrate satellite0 instrument0 groundstation2)
(turn_to satellite0 phenomenon4 groundstation2)
(take_image satellite0 phenomenon4 instrument0 thermograph0)
(turn_to satellite0 star5 phenomenon4)
(take_image satellite0 star5 instrument0 thermograph0)
(turn_to satellite0 phenomenon6 star5)
(take_image satellite0 phenomenon6 instrument0 thermograph0)
"""


def _execute(task, plan_text: str):
    """Run a sequential plan with the semantics oracle: (state, failing step or None)."""
    index = task.action_index()
    state = S.State(task.init.copy(), task.init_values.copy())
    for k, line in enumerate(plan_text.split("\n")):
        if not line.strip():
            continue
        name, *args = line.strip("()").split()
        ok = [i for i in index.get((name, tuple(args)), ()) if S.holds(task.actions[i].start, state)]
        if not ok:
            return state, k
        state = S.apply(task.actions[ok[0]].start_effect, state)
    return state, None


@pytest.mark.parametrize("fuel", [112, 1000])
def test_grounded_numeric_semantics_agree_with_val(tmp_path, val, fuel):
    d, p = instance("satellite-numeric", 1)
    text = p.read_text().replace("(= (fuel satellite0) 112)", f"(= (fuel satellite0) {fuel})")
    problem_file = tmp_path / "problem.pddl"
    problem_file.write_text(text)
    task = ground(*load(d, problem_file))
    state, failed = _execute(task, _SAT_PLAN)
    verdict = val(d, problem_file, _SAT_PLAN)
    assert verdict.valid == (failed is None and S.holds_any(task.goal, state))
    if fuel == 112:  # 50.73 + 39.73 + 64.5 > 112: the third turn_to lacks fuel
        assert failed == 5
    else:
        used = state.values[task.fluents.index(("fuel-used", ()))]
        assert used == pytest.approx(50.73 + 39.73 + 64.5 + 29.32)
        assert verdict.value == pytest.approx(used)


def test_grounded_blocks_semantics_agree_with_val(val):
    d, p = instance("blocks", 1)
    task = ground(*load(d, p))
    good = "(pick-up b)\n(stack b a)\n(pick-up c)\n(stack c b)\n(pick-up d)\n(stack d c)\n"
    bad = "(pick-up b)\n(stack b a)\n(pick-up c)\n(stack c a)\n"
    state, failed = _execute(task, good)
    assert failed is None and S.holds_any(task.goal, state) and val(d, p, good).valid
    _, failed = _execute(task, bad)
    assert failed == 3 and not val(d, p, bad).valid
