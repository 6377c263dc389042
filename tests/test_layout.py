"""The layout the packages promise: every ``python -m experiments`` command is the module of its name in
``experiments/commands/`` and nothing else lives there, and no function of the packages is over 60 lines (its
docstring aside; typing stubs under ``if TYPE_CHECKING:`` aside). The parameter limit is
``tests/test_architecture.py``'s."""

from __future__ import annotations

import ast
import importlib
from collections.abc import Iterator
from pathlib import Path

import pytest

from experiments.__main__ import COMMANDS, command_module

ROOT = Path(__file__).parents[1]
MAX_LINES = 60


def test_every_command_is_the_module_of_its_name():
    folder = ROOT / "experiments" / "commands"
    modules = {p.stem for p in folder.glob("*.py")} - {"__init__"}
    assert modules == {name.replace("-", "_") for name in COMMANDS}
    assert not [p.name for p in folder.iterdir() if p.is_dir() and p.name != "__pycache__"]
    for name in COMMANDS:
        module = importlib.import_module(command_module(name))
        assert callable(module.main), f"{module.__name__} has no main(argv)"


def _functions(tree: ast.AST) -> Iterator[ast.FunctionDef | ast.AsyncFunctionDef]:
    """Every function of ``tree``, nested ones included, except those under ``if TYPE_CHECKING:``."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            continue
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            yield node
        yield from _functions(node)


def _lines(f: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """The function's lines from ``def`` to its last, its docstring left out."""
    n = f.end_lineno - f.lineno + 1
    first = f.body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
        n -= first.end_lineno - first.lineno + 1
    return n


def too_long(folder: str) -> list[str]:
    """``path:line name (N lines)`` of every function under ``folder`` over the limit."""
    found = []
    for path in sorted((ROOT / folder).rglob("*.py")):
        for f in _functions(ast.parse(path.read_text(encoding="utf-8"))):
            if _lines(f) > MAX_LINES:
                found.append(f"{path.relative_to(ROOT)}:{f.lineno} {f.name} ({_lines(f)} lines)")
    return found


@pytest.mark.parametrize("folder", ["microrts_env", "bt_gp", "experiments"])
def test_no_function_is_over_60_lines(folder):
    assert too_long(folder) == []
