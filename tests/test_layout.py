"""The layout the packages promise: every ``python -m experiments`` command is the module of its name in
``experiments/commands/`` and nothing else lives there, and no function of the packages is over 60 lines (its
docstring aside) or takes more than 12 parameters (typing stubs under ``if TYPE_CHECKING:`` aside, such as
``EpisodeSpec``'s spelled-out ``__init__``)."""

from __future__ import annotations

import ast
import importlib
from collections.abc import Iterator
from pathlib import Path

import pytest

from experiments.__main__ import COMMANDS, command_module

ROOT = Path(__file__).parents[1]
MAX_LINES = 60
MAX_PARAMETERS = 12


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


def _parameters(f: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    a = f.args
    return len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None) + (a.kwarg is not None)


def too_long(folder: str) -> list[str]:
    """``path:line name (N lines, P parameters)`` of every function under ``folder`` that breaks a limit."""
    found = []
    for path in sorted((ROOT / folder).rglob("*.py")):
        for f in _functions(ast.parse(path.read_text(encoding="utf-8"))):
            lines, parameters = _lines(f), _parameters(f)
            if lines > MAX_LINES or parameters > MAX_PARAMETERS:
                where = path.relative_to(ROOT)
                found.append(f"{where}:{f.lineno} {f.name} ({lines} lines, {parameters} parameters)")
    return found


OTHER_CHANGES = pytest.mark.xfail(
    strict=True,
    reason="functions split by the engine's, the envs' and bt_gp's own changes: pathfinding._search, "
    "rewards.tick_rewards, BatchCore.__init__, TacticalParallelEnv.__init__, BTController.play, evolution._run, "
    "the gate's tick",
)


@pytest.mark.parametrize(
    "folder",
    [
        "experiments",
        "microrts_env/trace",
        pytest.param("microrts_env", marks=OTHER_CHANGES),
        pytest.param("bt_gp", marks=OTHER_CHANGES),
    ],
)
def test_no_function_is_over_60_lines_or_12_parameters(folder):
    assert too_long(folder) == []
