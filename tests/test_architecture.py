"""The package's shape, read from its source: imports point down the three floors, kernels take records, and no
signature is a long list of positional parameters."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
FLOORS = ("microrts_env", "bt_gp", "experiments")  # each may import only the floors before it
STATE_ARRAYS = {"units", "grid", "glob", "utt", "pa", "events"}
MAX_PARAMETERS = 12


def _modules(*packages: str) -> list[Path]:
    return sorted(p for package in packages for p in (ROOT / package).rglob("*.py"))


def _functions(path: Path) -> list[ast.FunctionDef]:
    return [n for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.FunctionDef)]


def _is_kernel(fn: ast.FunctionDef) -> bool:
    return any(isinstance(d, ast.Name) and d.id in ("kernel", "leaf_kernel") for d in fn.decorator_list)


def _imported(path: Path) -> set[str]:
    """The top-level packages ``path`` imports (relative imports resolved inside its own package)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            names.add(path.relative_to(ROOT).parts[0] if node.level else (node.module or "").split(".")[0])
    return names


@pytest.mark.parametrize("floor", FLOORS)
def test_imports_point_down_the_floors(floor):
    above = set(FLOORS[FLOORS.index(floor) + 1 :])
    wrong = {str(p.relative_to(ROOT)): sorted(_imported(p) & above) for p in _modules(floor) if _imported(p) & above}
    assert not wrong, f"{floor} imports a floor above it: {wrong}"


def test_the_fused_path_does_not_import_the_env_api_shim():
    source = (ROOT / "bt_gp" / "fused.py").read_text()
    assert "shim" not in {n.module for n in ast.walk(ast.parse(source)) if isinstance(n, ast.ImportFrom)}


def test_kernels_take_a_state_record_not_its_arrays():
    """A kernel that needs two or more of the game's arrays takes the ``State`` record instead."""
    loose = [
        f"{p.relative_to(ROOT)}:{fn.lineno} {fn.name}"
        for p in _modules("microrts_env", "bt_gp")
        for fn in _functions(p)
        if _is_kernel(fn) and len(STATE_ARRAYS & {a.arg for a in fn.args.args}) >= 2
    ]
    assert not loose, f"kernels taking loose state arrays: {loose}"


def test_no_signature_is_a_long_list():
    """No compiled kernel takes more than 12 parameters; no Python function more than 12 positional ones
    (keyword-only options aside)."""
    long = []
    for p in _modules(*FLOORS):
        for fn in _functions(p):
            positional = [a.arg for a in fn.args.posonlyargs + fn.args.args if a.arg not in ("self", "cls")]
            counted = positional + [a.arg for a in fn.args.kwonlyargs] if _is_kernel(fn) else positional
            if len(counted) > MAX_PARAMETERS:
                long.append(f"{p.relative_to(ROOT)}:{fn.lineno} {fn.name} ({len(counted)})")
    assert not long, f"signatures over {MAX_PARAMETERS} parameters: {long}"


def test_the_checks_see_what_they_check():
    """The source walk finds the engine's kernels and records (so the tests above cannot pass vacuously)."""
    rules = _functions(ROOT / "microrts_env" / "engine" / "rules.py")
    cycle = next(fn for fn in rules if fn.name == "cycle")
    assert _is_kernel(cycle) and [a.arg for a in cycle.args.args] == ["s"]
    assert sum(_is_kernel(fn) for p in _modules("microrts_env", "bt_gp") for fn in _functions(p)) > 60
    assert "microrts_env" in _imported(ROOT / "bt_gp" / "fused.py")
