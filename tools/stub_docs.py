#!/usr/bin/env python3
"""Write the native module's docstrings into its stub, ``python/basepose/_basepose.pyi``.

The Rust doc comments of the bindings are the one source of the Python documentation: pyo3 makes
them the native objects' ``__doc__`` (what ``help()`` shows), and this tool copies each of them
into the stub (what editors and type checkers show), for every class, function, method and
property the stub declares. ``--check`` changes nothing and exits 1 when the stub is out of date
(``tests/test_package.py`` runs it).

Usage:  python tools/stub_docs.py [--check]   (after ``make build``)
"""

from __future__ import annotations

import argparse
import ast
import inspect
import sys
from pathlib import Path

import basepose._basepose as native

STUB = Path(__file__).resolve().parents[1] / "python" / "basepose" / "_basepose.pyi"

#: An edit of the stub: replace lines ``first..last`` (0-based, inclusive; ``last == first - 1``
#: inserts before ``first``) with ``lines``.
Edit = tuple[int, int, list[str]]


def docstring_lines(doc: str, indent: int) -> list[str]:
    """``doc`` as the lines of a docstring indented by ``indent`` spaces."""
    pad = " " * indent
    quote = 'r"""' if "\\" in doc else '"""'
    lines = doc.splitlines()
    if len(lines) == 1:
        return [f'{pad}{quote}{doc}"""']
    return [f"{pad}{quote}{lines[0]}", *(f"{pad}{line}" if line else "" for line in lines[1:]), f'{pad}"""']


def is_docstring(node: ast.stmt) -> bool:
    return (
        isinstance(node, ast.Expr)
        and isinstance(node.value, ast.Constant)
        and isinstance(node.value.value, str)
    )


def is_ellipsis(node: ast.stmt) -> bool:
    return (
        isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and node.value.value is Ellipsis
    )


def edit_for(node: ast.FunctionDef | ast.ClassDef, doc: str, lines: list[str]) -> Edit:
    """The edit that gives ``node`` the docstring ``doc``."""
    new = docstring_lines(doc, node.col_offset + 4)
    first = node.body[0]
    row = first.lineno - 1
    decorators = getattr(first, "decorator_list", [])
    if decorators:
        # Insert above the first member's decorators, not between them and its `def`.
        row = min(d.lineno for d in decorators) - 1
        return row, row - 1, new
    if is_ellipsis(first) and lines[row].rstrip().endswith(": ..."):
        # `def f(...) -> T: ...` or `class C(...): ...`: the body shares the header's last line.
        header = lines[row].rstrip()
        return row, row, [header[: -len(" ...")], *new]
    if is_docstring(first):
        return row, first.end_lineno - 1 if first.end_lineno else row, new
    if is_ellipsis(first) and len(node.body) == 1:
        return row, row, new
    return row, row - 1, new


def collect(body: list[ast.stmt], owner: object, lines: list[str], edits: list[Edit]) -> None:
    """The edits for the classes and functions of ``body``, whose runtime namespace is ``owner``."""
    seen: set[str] = set()
    for node in body:
        if not isinstance(node, (ast.FunctionDef, ast.ClassDef)) or node.name in seen:
            continue
        seen.add(node.name)  # an overloaded function is documented once, on its first overload
        if node.name.startswith("_"):
            continue
        target = getattr(owner, node.name, None)
        doc = getattr(target, "__doc__", None)
        if target is None or not doc:
            continue
        edits.append(edit_for(node, inspect.cleandoc(doc), lines))
        if isinstance(node, ast.ClassDef):
            collect(node.body, target, lines, edits)


def documented(source: str) -> str:
    """The stub with every declared object's docstring set to the runtime one."""
    lines = source.splitlines()
    edits: list[Edit] = []
    collect(ast.parse(source).body, native, lines, edits)
    for first, last, new in sorted(edits, key=lambda e: -e[0]):
        lines[first : last + 1] = new
    return "\n".join(lines) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--check", action="store_true", help="exit 1 if the stub is out of date")
    args = parser.parse_args()
    source = STUB.read_text()
    updated = documented(source)
    if args.check:
        if updated != source:
            print(f"{STUB} is out of date: run python tools/stub_docs.py", file=sys.stderr)
            return 1
        return 0
    STUB.write_text(updated)
    return 0


if __name__ == "__main__":
    sys.exit(main())
