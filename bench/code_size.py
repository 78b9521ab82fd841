"""Module and function lengths of the package: where the long code is.

    python bench/code_size.py [--top 15] [--under planner/ga]

Prints the longest modules and functions (lines, parameters, deepest
nesting), the tables the restructuring issue asks for before and after.
"""

from __future__ import annotations

import argparse
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_NESTING = (ast.If, ast.For, ast.While, ast.With, ast.Try, ast.FunctionDef, ast.AsyncFunctionDef)


def _depth(node: ast.AST, level: int = 0) -> int:
    """Deepest block nesting below ``node`` (its own body counts as 0)."""
    deepest = level
    for child in ast.iter_child_nodes(node):
        deeper = level + 1 if isinstance(child, _NESTING) else level
        deepest = max(deepest, _depth(child, deeper))
    return deepest


def functions(path: Path):
    """(qualified name, lines, parameters, nesting) of every function in ``path``."""
    tree = ast.parse(path.read_text())
    out = []

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = child.args
                n = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs)
                out.append((prefix + child.name, child.end_lineno - child.lineno + 1, n,
                            _depth(child)))
                visit(child, prefix + child.name + ".")
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")

    visit(tree, "")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=15)
    ap.add_argument("--under", default="planner")
    args = ap.parse_args()
    files = sorted((ROOT / args.under).rglob("*.py"))
    mods = sorted(((len(f.read_text().splitlines()), f.relative_to(ROOT)) for f in files),
                  reverse=True)
    print(f"{'lines':>6}  module")
    for n, f in mods[:args.top]:
        print(f"{n:>6}  {f}")
    rows = sorted(((n, p, d, f"{f.relative_to(ROOT)}:{name}") for f in files
                   for name, n, p, d in functions(f)), reverse=True)
    print(f"\n{'lines':>6} {'params':>6} {'depth':>5}  function")
    for n, p, d, name in rows[:args.top]:
        print(f"{n:>6} {p:>6} {d:>5}  {name}")
    print(f"\n{len(files)} modules, {sum(n for n, _ in mods)} lines, {len(rows)} functions,"
          f" {sum(1 for r in rows if r[0] > 60)} longer than 60 lines")


if __name__ == "__main__":
    main()
