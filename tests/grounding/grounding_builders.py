"""Terse constructors for lifted models in tests (no parser needed)."""

from __future__ import annotations

from planner.pddl import model as M


def term(s: str):
    return M.Variable(s) if s.startswith("?") else M.Constant(s)


def atom(pred: str, *args: str) -> M.Atom:
    return M.Atom(pred, tuple(term(a) for a in args))


def neg(pred: str, *args: str) -> M.Not:
    return M.Not(atom(pred, *args))


def AND(*parts) -> M.And:
    return M.And(tuple(parts))


def OR(*parts) -> M.Or:
    return M.Or(tuple(parts))


def add(pred: str, *args: str) -> M.AddEffect:
    return M.AddEffect(atom(pred, *args))


def dele(pred: str, *args: str) -> M.DeleteEffect:
    return M.DeleteEffect(atom(pred, *args))


def params(spec: str) -> tuple[M.TypedName, ...]:
    """``"?x ?y - block ?z - (either a b)"`` -> typed names (untyped = object)."""
    out: list[M.TypedName] = []
    pending: list[str] = []
    tokens = spec.replace("(", " ( ").replace(")", " ) ").split()
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        if tok == "-":
            if tokens[i + 1] == "(":
                j = tokens.index(")", i)
                types = tuple(tokens[i + 3:j])
                i = j + 1
            else:
                types = (tokens[i + 1],)
                i += 2
            out += [M.TypedName(n, types) for n in pending]
            pending = []
            continue
        pending.append(tok)
        i += 1
    out += [M.TypedName(n) for n in pending]
    return tuple(out)


def fluent(fn: str, *args: str) -> M.FluentRef:
    return M.FluentRef(fn, tuple(term(a) for a in args))


def num(v: float) -> M.Number:
    return M.Number(float(v))


def action(name: str, pars: str, pre, *effects) -> M.Action:
    return M.Action(name, params(pars), pre if pre is not None else M.And(()), tuple(effects))


def domain(name: str, actions, predicates=(), types=(), constants="", functions=(),
           requirements=("strips", "typing")) -> M.Domain:
    tdecls = tuple(M.TypeDecl(n, tuple(p.split("|"))) for n, p in types)
    preds = tuple(M.Predicate(p, ()) for p in predicates)
    funcs = tuple(M.Function(f, ()) for f in functions)
    return M.Domain(name, tuple(requirements), tdecls, params(constants), preds, funcs,
                    tuple(actions))


def problem(name: str, objects: str, init, goal, numeric_init=(), metric=None,
            domain_name: str = "d") -> M.Problem:
    return M.Problem(name, domain_name, (), params(objects), tuple(init),
                     tuple(M.NumericInit(f, float(v)) for f, v in numeric_init), goal, metric)


def blocks_domain() -> M.Domain:
    return domain("blocks", [
        action("pick-up", "?x - block", AND(atom("clear", "?x"), atom("ontable", "?x"),
                                           atom("handempty")),
               dele("ontable", "?x"), dele("clear", "?x"), dele("handempty"),
               add("holding", "?x")),
        action("put-down", "?x - block", atom("holding", "?x"),
               dele("holding", "?x"), add("clear", "?x"), add("handempty"),
               add("ontable", "?x")),
        action("stack", "?x - block ?y - block", AND(atom("holding", "?x"), atom("clear", "?y")),
               dele("holding", "?x"), dele("clear", "?y"), add("clear", "?x"),
               add("handempty"), add("on", "?x", "?y")),
        action("unstack", "?x - block ?y - block",
               AND(atom("on", "?x", "?y"), atom("clear", "?x"), atom("handempty")),
               add("holding", "?x"), add("clear", "?y"), dele("clear", "?x"),
               dele("handempty"), dele("on", "?x", "?y")),
    ], predicates=("on", "ontable", "clear", "handempty", "holding"),
        types=[("block", "object")])


def blocks_problem() -> M.Problem:
    """IPC 2000 blocks instance-1: C on A, A B D on the table; goal D-C-B-A."""
    return problem("blocks-4-0", "d b a c - block",
                   [atom("clear", "c"), atom("clear", "a"), atom("clear", "b"),
                    atom("clear", "d"), atom("ontable", "c"), atom("ontable", "a"),
                    atom("ontable", "b"), atom("ontable", "d"), atom("handempty")],
                   AND(atom("on", "d", "c"), atom("on", "c", "b"), atom("on", "b", "a")))
