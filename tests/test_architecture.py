"""The package's shape, read from its source: imports point down the three floors, kernels take records, and no
signature is a long list of positional parameters."""

from __future__ import annotations

import ast
import functools
from collections.abc import Callable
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
    source = (ROOT / "bt_gp" / "evaluation" / "fused.py").read_text()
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


def _typing_stubs(path: Path) -> set[tuple[str, int]]:
    """The (name, line) of the functions under an ``if TYPE_CHECKING:`` block: signatures for the type checker (such as
    ``EpisodeSpec``'s spelled-out ``__init__``), not code that runs."""
    blocks = [
        n
        for n in ast.walk(ast.parse(path.read_text()))
        if isinstance(n, ast.If) and isinstance(n.test, ast.Name) and n.test.id == "TYPE_CHECKING"
    ]
    return {
        (fn.name, fn.lineno)
        for block in blocks
        for stmt in block.body
        for fn in ast.walk(stmt)
        if isinstance(fn, ast.FunctionDef)
    }


def test_no_signature_is_a_long_list():
    """No function takes more than 12 parameters of any kind, keyword-only ones included (``self``, ``cls`` and
    ``*args`` / ``**kwargs`` aside; typing stubs aside): a longer list is a record (a kernel's ``State``, a config)
    or an ``EpisodeSpec``."""
    long = []
    for p in _modules(*FLOORS):
        stubs = _typing_stubs(p)
        for fn in _functions(p):
            if (fn.name, fn.lineno) in stubs:
                continue
            named = [a.arg for a in fn.args.posonlyargs + fn.args.args + fn.args.kwonlyargs]
            counted = [a for a in named if a not in ("self", "cls")]
            if len(counted) > MAX_PARAMETERS:
                long.append(f"{p.relative_to(ROOT)}:{fn.lineno} {fn.name} ({len(counted)})")
    assert not long, f"signatures over {MAX_PARAMETERS} parameters: {long}"


def test_the_checks_see_what_they_check():
    """The source walk finds the engine's kernels and records (so the tests above cannot pass vacuously)."""
    rules = _functions(ROOT / "microrts_env" / "engine" / "rules.py")
    cycle = next(fn for fn in rules if fn.name == "cycle")
    assert _is_kernel(cycle) and [a.arg for a in cycle.args.args] == ["s"]
    assert sum(_is_kernel(fn) for p in _modules("microrts_env", "bt_gp") for fn in _functions(p)) > 60
    assert "microrts_env" in _imported(ROOT / "bt_gp" / "evaluation" / "fused.py")


# ---- one home per rule (docs/architecture.md) ------------------------------------------------------------------
@functools.cache
def _trees() -> tuple[tuple[str, ast.Module], ...]:
    """(path relative to the root, parsed module) of every module of the three floors."""
    return tuple((p.relative_to(ROOT).as_posix(), ast.parse(p.read_text())) for p in _modules(*FLOORS))


def _where(found: Callable[[ast.AST], bool]) -> set[str]:
    """``path:line`` of every node of the three floors for which ``found`` holds."""
    return {f"{path}:{node.lineno}" for path, tree in _trees() for node in ast.walk(tree) if found(node)}


def _outside(home: set[str], places: set[str]) -> list[str]:
    return sorted(p for p in places if p.split(":")[0] not in home)


def _uses(names: set[str]) -> Callable[[ast.AST], bool]:
    """A node that reads, writes or imports one of ``names`` (attributes included)."""

    def uses(node: ast.AST) -> bool:
        if isinstance(node, ast.Name):
            return node.id in names
        if isinstance(node, ast.Attribute):
            return node.attr in names
        return isinstance(node, ast.ImportFrom) and bool(names & {a.name for a in node.names})

    return uses


def test_java_random_seeding_lives_in_jrandom():
    """``java.util.Random``'s multiplier (0x5DEECE66D) and its 48-bit mask, the seeding of a stream among them,
    are written and read in ``engine/jrandom.py`` only: other modules seed streams with ``jrandom.seed_streams``."""
    places = _where(_uses({"MULTIPLIER", "MASK"})) | _where(
        lambda n: isinstance(n, ast.Constant) and n.value == 0x5DEECE66D
    )
    wrong = _outside({"microrts_env/engine/jrandom.py"}, places)
    assert not wrong, wrong


def test_the_game_cycle_is_written_once():
    """Whether anybody can act (``rules.next_event_time``) is asked by the one cycle of ``engine/loop.py`` only;
    ``engine.game.play``, the env step and the fused evaluator drive that cycle."""
    wrong = _outside(
        {"microrts_env/engine/rules.py", "microrts_env/engine/loop.py"}, _where(_uses({"next_event_time"}))
    )
    assert not wrong, wrong
    drivers = {p.split(":")[0] for p in _where(_uses({"next_cycle", "issue_orders"}))}
    assert {"microrts_env/engine/game.py", "microrts_env/envs/step.py", "bt_gp/evaluation/fused.py"} <= drivers


def _f_base_formula(node: ast.AST) -> bool:
    """A sum with a difference in it that names hit points and damage."""
    if not (isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add)):
        return False
    text = ast.unparse(node).lower()
    return (
        "hp" in text
        and "dam" in text
        and any(isinstance(n, ast.BinOp) and isinstance(n.op, ast.Sub) for n in ast.walk(node))
    )


def test_f_base_is_written_in_the_reward_module_only():
    """Eq. 8, ``(hp_Blue - hp_Red) + (damage_Blue - damage_Red)``, is computed by ``rewards.f_base`` alone: no
    other module adds a difference of hit points to a difference of damage."""
    wrong = _outside({"microrts_env/envs/rewards.py"}, _where(_f_base_formula))
    assert not wrong, wrong


def test_the_potential_terms_are_named_in_the_reward_module_only():
    """The state terms of the potential (spacing and formation) are picked out in ``envs/rewards.py`` only
    (``POTENTIAL_TERMS``, ``unit_potential``, ``potential``, ``potential_shaped``)."""
    places = _where(_uses({"RC_SPACING", "RC_FORMATION"})) | _where(
        lambda n: isinstance(n, ast.Constant) and n.value in ("spacing", "formation")
    )
    wrong = _outside({"microrts_env/envs/rewards.py"}, places)
    assert not wrong, wrong


def _assigns(names: set[str]) -> Callable[[ast.AST], bool]:
    """An assignment to one of ``names``."""
    return lambda n: (
        isinstance(n, ast.Assign)
        and any(isinstance(t, ast.Name) and t.id in names for target in n.targets for t in ast.walk(target))
    )


def test_the_tactical_action_ids_are_defined_in_actions_only():
    """ACE, ACB, MTCA and IDLE get their ids in ``envs/actions.py`` alone; bt_gp's nodes and gate import them."""
    wrong = _outside({"microrts_env/envs/actions.py"}, _where(_assigns({"ACE", "ACB", "MTCA", "IDLE"})))
    assert not wrong, wrong


def test_the_engine_seed_range_is_written_once():
    """The engine seed's range, ``2**63 - 1``, is ``seedseq.ENGINE_SEEDS``: written nowhere else."""
    places = _where(lambda n: isinstance(n, ast.BinOp) and ast.unparse(n) == "2 ** 63 - 1") | _where(
        lambda n: isinstance(n, ast.Constant) and n.value == 2**63 - 1
    )
    wrong = _outside({"microrts_env/engine/seedseq.py"}, places)
    assert not wrong, wrong


def test_the_reset_order_is_written_once():
    """A reset's draws (engine seed, opponent, layout, random start) are made in ``core.episode_start`` only:
    nothing else calls ``draw_opponent``, ``draw_scenario`` or ``jittered``."""
    places = _where(
        lambda n: (
            isinstance(n, ast.Call)
            and isinstance(n.func, ast.Attribute)
            and n.func.attr in ("draw_opponent", "draw_scenario", "jittered")
        )
    )
    wrong = _outside({"microrts_env/envs/core.py"}, places)
    assert not wrong, wrong


# ---- one home per rule: the episode defaults, the backend names, the checks of settings -------
def _constants(path: Path) -> list[ast.Constant]:
    return [n for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.Constant)]


def test_the_cycle_default_is_written_once_in_the_spec():
    """The 3000-cycle default is ``EpisodeSpec``'s (``spec.MAX_CYCLES``): the literal is in no other module, and the
    engine's ``Game``, the Gymnasium registration and the trace recorder read it from there."""
    import inspect

    import gymnasium

    from microrts_env import EpisodeSpec, Game, Scenario
    from microrts_env.envs.spec import MAX_CYCLES
    from microrts_env.trace import record

    written = [
        f"{p.relative_to(ROOT)}:{c.lineno}"
        for p in _modules(*FLOORS)
        for c in _constants(p)
        if type(c.value) is int and c.value == MAX_CYCLES
    ]
    assert written == [f"microrts_env/envs/spec.py:{_line_of(ROOT / 'microrts_env/envs/spec.py', 'MAX_CYCLES = ')}"]
    assert EpisodeSpec().max_cycles == MAX_CYCLES == Game(Scenario.default()).max_cycles
    assert gymnasium.spec("MicroRTS/Tactical-v0").max_episode_steps == MAX_CYCLES
    assert inspect.signature(record).parameters["max_cycles"].default == MAX_CYCLES


def _line_of(path: Path, text: str) -> int:
    return next(k for k, line in enumerate(path.read_text().splitlines(), 1) if line.startswith(text))


def test_the_backend_names_are_written_once_in_the_backends_module():
    """No module but ``bt_gp/runs/backends.py`` spells the backends' names as a collection (``BACKENDS`` is their home;
    the config's check and the CLI's choices read it)."""
    from bt_gp.runs.backends import BACKENDS

    spelled = [
        f"{p.relative_to(ROOT)}:{n.lineno}"
        for p in _modules(*FLOORS)
        for n in ast.walk(ast.parse(p.read_text()))
        if isinstance(n, (ast.Tuple, ast.List, ast.Set))
        and {e.value for e in n.elts if isinstance(e, ast.Constant)} >= set(BACKENDS)
    ]
    assert spelled == [f"bt_gp/runs/backends.py:{_line_of(ROOT / 'bt_gp/runs/backends.py', 'BACKENDS = ')}"]


def test_integers_and_flags_are_told_apart_only_in_the_checking_module():
    """What counts as an integer (not a bool) or a flag is decided in ``microrts_env/validation.py`` alone: no other
    module names numpy's bool or calls ``operator.index`` / ``numbers.Integral``."""
    decided = [
        f"{p.relative_to(ROOT)}:{n.lineno}"
        for p in _modules(*FLOORS)
        if p != ROOT / "microrts_env" / "validation.py"
        for n in ast.walk(ast.parse(p.read_text()))
        if isinstance(n, ast.Attribute)
        and isinstance(n.value, ast.Name)
        and (n.value.id, n.attr) in {("np", "bool_"), ("operator", "index"), ("numbers", "Integral")}
    ]
    assert not decided, f"integer / flag checks outside microrts_env.validation: {decided}"
