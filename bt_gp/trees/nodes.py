"""Behaviour-tree nodes, the compiled (prefix int array) form, DEAP-string parsing, height and export.

Node codes (prefix order, one int per node):

| code | name | kind | arity |
|---|---|---|---|
| 0-3 | ACE, ACB, MTCA, IDLE | actuators (= the env's tactical action ids) | 0 |
| 4-6 | CFE, CFA, CFB | conditions | 0 |
| 7, 8 | Selector2, Selector3 | control: first child that does not fail | 2, 3 |
| 9, 10 | Sequence2, Sequence3 | control: first child that does not succeed | 2, 3 |
| 11-17 | HARVEST, TRAIN_WORKER, TRAIN_LIGHT, TRAIN_HEAVY, TRAIN_RANGED, BUILD_BARRACKS, BUILD_BASE | full game | 0 |
| 18-20 | HAS_RES, HAS_BARRACKS, ENEMY_STRONGER | full-game conditions | 0 |

The full-game terminals (codes 11-20, :data:`FULLGAME_TERMINALS`) belong to the full-game primitive set
(``bt_gp.fullgame``, ``Config.primitives = "fullgame"``); the paper's set, and the paper's Q-table of 7 keys, use
codes 0-10 only.

A tree is written as its DEAP string, e.g. ``Selector2(Sequence2(CFE, ACE), MTCA)``.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

from microrts_env._jit import kernel, leaf_kernel
from microrts_env.envs.actions import N_TACTICAL, TACTICAL_NAMES

# the actuators' codes are the env's tactical action ids (ACE, ACB, MTCA, IDLE), the other nodes' follow them
CFE, CFA, CFB, SEL2, SEL3, SEQ2, SEQ3 = range(N_TACTICAL, N_TACTICAL + 7)
ACTUATORS = TACTICAL_NAMES
CONDITIONS = ("CFE", "CFA", "CFB")
CONTROLS = ("Selector2", "Selector3", "Sequence2", "Sequence3")
# the full-game terminals, after the controls (so that the paper's codes stay what they are)
FULLGAME_ACTUATORS = (
    "HARVEST",
    "TRAIN_WORKER",
    "TRAIN_LIGHT",
    "TRAIN_HEAVY",
    "TRAIN_RANGED",
    "BUILD_BARRACKS",
    "BUILD_BASE",
)
FULLGAME_CONDITIONS = ("HAS_RES", "HAS_BARRACKS", "ENEMY_STRONGER")
HARVEST = SEQ3 + 1
"""The code of the first full-game actuator; actuator k of :data:`FULLGAME_ACTUATORS` is ``HARVEST + k``."""
HAS_RES = HARVEST + len(FULLGAME_ACTUATORS)
"""The code of the first full-game condition; condition k of :data:`FULLGAME_CONDITIONS` is ``HAS_RES + k``."""
NAMES = ACTUATORS + CONDITIONS + CONTROLS + FULLGAME_ACTUATORS + FULLGAME_CONDITIONS
ARITY = (0, 0, 0, 0, 0, 0, 0, 2, 3, 2, 3) + (0,) * (len(FULLGAME_ACTUATORS) + len(FULLGAME_CONDITIONS))
TERMINALS = ACTUATORS + CONDITIONS
FULLGAME_TERMINALS = TERMINALS + FULLGAME_ACTUATORS + FULLGAME_CONDITIONS
"""The terminals of the full-game primitive set: the paper's seven, then the economy's actuators and conditions."""
DESCRIPTIONS = {
    "ACE": "attack the closest enemy unit",
    "ACB": "attack the closest enemy building",
    "MTCA": "move toward the closest ally",
    "IDLE": "idle (attack an enemy in range)",
    "CFE": "an enemy unit exists?",
    "CFA": "an ally within distance 2?",
    "CFB": "an enemy building exists?",
    "HARVEST": "harvest the closest resource (return it when carrying)",
    "TRAIN_WORKER": "train a Worker",
    "TRAIN_LIGHT": "train a Light",
    "TRAIN_HEAVY": "train a Heavy",
    "TRAIN_RANGED": "train a Ranged",
    "BUILD_BARRACKS": "build a Barracks",
    "BUILD_BASE": "build a Base",
    "HAS_RES": "resources for the cheapest unit?",
    "HAS_BARRACKS": "an own Barracks exists?",
    "ENEMY_STRONGER": "enemy army hp above ours?",
}
# Q-learning keys in the paper's Table 1 order (the gate's action set)
KEYS = ("ACE", "ACB", "MTCA", "CFE", "CFA", "CFB", "IDLE")
FULLGAME_KEYS = KEYS + FULLGAME_ACTUATORS + FULLGAME_CONDITIONS
"""The full-game gate's keys: the paper's seven, then one per full-game terminal (key ``7 + k`` for code
``HARVEST + k``)."""
# node code -> key, -1 for controls
KEY_OF_CODE = (0, 1, 2, 6, 3, 4, 5, -1, -1, -1, -1) + tuple(range(len(KEYS), len(FULLGAME_KEYS)))

_TOKEN = re.compile(r"\s*(?:([A-Za-z_][A-Za-z0-9_]*|[(),])|(\S))")  # a token, or (group 2) a bad character
CODE_OF = {name: code for code, name in enumerate(NAMES)}
_NODE, _OPEN, _AFTER_CHILD, _END = range(4)  # what the parser expects next: a node, "(", "," or ")", nothing


class BTSyntaxError(ValueError):
    """A behaviour-tree string is malformed (the message says where)."""


def parse(text: str) -> list[int]:
    """Node codes, in prefix order, of a DEAP-style BT string (``Selector2(CFE, ACE)``); one pass over the tokens
    with an explicit stack of the open control nodes."""
    if not isinstance(text, str):
        raise BTSyntaxError(f"a BT string is required, got {type(text).__name__}")
    codes: list[int] = []
    open_nodes: list[list] = []  # [children still expected, code, position] per open control node
    expect = _NODE
    for m in _TOKEN.finditer(text):
        token, bad = m.groups()
        if bad is not None:
            raise BTSyntaxError(f"unexpected character {bad!r} at position {m.start(2)} in {text!r}")
        at = m.start(1)
        if expect == _OPEN:
            if token != "(":
                _, code, start = open_nodes[-1]
                raise BTSyntaxError(f"{NAMES[code]} at position {start} needs {ARITY[code]} children in parentheses")
            expect = _NODE
        elif expect == _NODE:
            code = CODE_OF.get(token)
            if code is None:
                if token in "(),":
                    raise BTSyntaxError(f"expected a BT node at position {at}, found {token!r} in {text!r}")
                raise BTSyntaxError(f"unknown BT node {token!r} at position {at}; expected one of {', '.join(NAMES)}")
            codes.append(code)
            if ARITY[code]:
                open_nodes.append([ARITY[code], code, at])
                expect = _OPEN
            else:
                expect = _AFTER_CHILD if open_nodes else _END
        elif expect == _AFTER_CHILD:
            node = open_nodes[-1]
            node[0] -= 1
            left, code, start = node
            if token == "," and left > 0:
                expect = _NODE
            elif token == ")" and left == 0:
                open_nodes.pop()
                expect = _AFTER_CHILD if open_nodes else _END
            elif token == ",":
                raise BTSyntaxError(
                    f"{NAMES[code]} at position {start} takes exactly {ARITY[code]} children in {text!r}"
                )
            else:
                raise BTSyntaxError(
                    f"{NAMES[code]} at position {start} needs {ARITY[code]} children, found "
                    f"{ARITY[code] - left} in {text!r}"
                )
        else:
            raise BTSyntaxError(f"trailing text after the tree at position {at} in {text!r}")
    if expect != _END:
        if not open_nodes:
            raise BTSyntaxError(f"unexpected end of BT string {text!r}")
        left, code, start = open_nodes[-1]
        found = ARITY[code] - left + (1 if expect == _AFTER_CHILD else 0)
        raise BTSyntaxError(
            f"{NAMES[code]} at position {start} needs {ARITY[code]} children, found {found} in {text!r}"
        )
    return codes


NODE, NEXT, LEFT, LOGROW = 2, 3, 4, 5  # compiled-tree rows of the tick's scratch stack


def compile_tree(tree: str | Sequence[int]) -> np.ndarray:
    """The compiled form ``int64[6, n]`` of a BT string or of its prefix node codes (:func:`parse`): row 0 node
    codes in prefix order, row 1 the index just past each node's subtree (so a control node's children start at
    ``i + 1`` and follow each other via row 1); rows 2-5 are the scratch stack of ``gate.tick`` (kept in the tree so
    that ticking allocates nothing). A code list that is not exactly one tree raises BTSyntaxError."""
    codes = _kernel_codes(tree)
    out = np.zeros((6, len(codes)), dtype=np.int64)
    out[0] = np.frombuffer(codes, dtype=np.uint8) if isinstance(codes, bytes) else codes
    _check_tree(codes, _subtree_ends(out[0], out, np.empty(len(codes), dtype=np.int64)))
    return out


def _kernel_codes(tree: str | Sequence[int] | bytes | np.ndarray) -> bytes | np.ndarray:
    """The prefix node codes of a BT string or of a code sequence as the tree kernels read them: ``bytes`` (one code
    each, as ``ScoredTree.codes`` gives them) as they are, anything else as int64 (BTSyntaxError unless it is a
    flat sequence of integers; the kernels check that they are node codes forming one tree)."""
    if isinstance(tree, bytes):
        return tree
    if isinstance(tree, str):
        return np.array(parse(tree), dtype=np.int64)
    arr = np.asarray(tree)
    if arr.size == 0:
        return np.zeros(0, dtype=np.int64)
    if arr.ndim != 1 or arr.dtype.kind not in "iu":
        raise BTSyntaxError(f"{tree!r} is not a list of node codes (integers 0-{len(NAMES) - 1})")
    return arr.astype(np.int64, copy=False)


_NOT_ONE_TREE, _NOT_A_CODE, _LACKS_CHILDREN = -2, -3, -4


def _check_tree(codes: bytes | np.ndarray, found: int) -> None:
    """BTSyntaxError for what a tree kernel ``found`` in ``codes``: a ``_NOT_*`` value, ``_LACKS_CHILDREN`` or the
    index of the rightmost node that lacks children; nothing for -1 (one tree)."""
    if found == -1:
        return
    listed = [int(c) for c in codes]
    if found == _LACKS_CHILDREN:
        found = _subtree_ends(
            np.array(listed, dtype=np.int64),
            np.zeros((2, len(listed)), dtype=np.int64),
            np.empty(len(listed), dtype=np.int64),
        )
    if found >= 0:
        raise BTSyntaxError(f"node {found} ({NAMES[listed[found]]}) lacks children in the code list {listed}")
    if found == _NOT_ONE_TREE:
        raise BTSyntaxError(f"the code list {listed} is not exactly one tree")
    if found == _NOT_A_CODE:
        raise BTSyntaxError(f"{listed} is not a list of node codes (integers 0-{len(NAMES) - 1})")


@leaf_kernel
def _bad_code(codes: bytes | np.ndarray) -> bool:
    """Whether some value of ``codes`` is not a node code."""
    for i in range(len(codes)):
        if codes[i] < 0 or codes[i] >= len(ARITY):
            return True
    return False


@kernel
def _subtree_ends(codes: np.ndarray, out: np.ndarray, stack: np.ndarray) -> int:
    """``out[1, i]`` = the index just past node i's subtree, for node ``codes`` in prefix order (``stack``
    int64[len(codes)] scratch); returns -1, ``_NOT_A_CODE``, the index of the rightmost node that lacks children,
    or ``_NOT_ONE_TREE`` when the codes are several trees or none."""
    if _bad_code(codes):
        return _NOT_A_CODE
    sp = 0  # stack[:sp]: ends of the subtrees to the right, the nearest on top
    for i in range(codes.shape[0] - 1, -1, -1):
        arity = ARITY[codes[i]]
        if sp < arity:
            return i
        end = i + 1
        for _ in range(arity):  # the last child's subtree ends where this node's does
            sp -= 1
            end = stack[sp]
        out[1, i] = end
        stack[sp] = end
        sp += 1
    return -1 if sp == 1 else _NOT_ONE_TREE


def height(tree: str | Sequence[int] | bytes) -> int:
    """Depth of the deepest node of a BT string or of its prefix node codes (a lone terminal: 0, as DEAP's
    ``PrimitiveTree.height`` counts); BTSyntaxError unless it is exactly one tree."""
    codes = tree if type(tree) is bytes else _kernel_codes(tree)
    h = _height(codes, np.empty(2 * len(codes) + 1, dtype=np.int64))
    if h < 0:
        _check_tree(codes, h)
    return h


@kernel
def _height(codes: bytes | np.ndarray, stack: np.ndarray) -> int:
    """The height of the tree of node ``codes`` in prefix order (``stack`` int64[2 * len(codes) + 1] scratch), or
    ``_NOT_A_CODE``, ``_NOT_ONE_TREE`` (none, or more after the first), ``_LACKS_CHILDREN`` (it ends early)."""
    if len(codes) == 0:
        return _NOT_ONE_TREE
    if _bad_code(codes):
        return _NOT_A_CODE
    stack[0] = 0
    sp = 1  # stack[:sp]: the depths of the nodes still to come, the next on top
    top = 0
    for i in range(len(codes)):
        if sp == 0:
            return _NOT_ONE_TREE
        sp -= 1
        depth = stack[sp]
        top = max(top, depth)
        for _ in range(ARITY[codes[i]]):
            stack[sp] = depth + 1
            sp += 1
    return top if sp == 0 else _LACKS_CHILDREN


_NAME_LENGTHS = np.array([len(name) for name in NAMES], dtype=np.int64)
_NAME_CHARS = np.array([list(name.ljust(max(_NAME_LENGTHS)).encode()) for name in NAMES], dtype=np.uint8)
_MOST_CHARS = int(max(_NAME_LENGTHS)) + 2
"""Characters per node of a tree's string, at most: a control writes its name, "(" and ")", a terminal its name and
at most one ", " (before its parent's next child)."""


def to_string(codes: Sequence[int] | bytes | np.ndarray) -> str:
    """The DEAP string of prefix node codes (inverse of :func:`parse`; ``str`` of the DEAP tree); BTSyntaxError
    unless they are exactly one tree."""
    arr = codes if type(codes) is bytes else _kernel_codes(codes)
    chars = np.empty(_MOST_CHARS * len(arr), dtype=np.uint8)
    n = _string_chars(arr, _NAME_CHARS, _NAME_LENGTHS, chars, np.empty(len(arr) + 1, dtype=np.int64))
    if n < 0:
        _check_tree(arr, n)
    return chars[:n].tobytes().decode("ascii")


@kernel
def _string_chars(
    codes: bytes | np.ndarray, names: np.ndarray, lengths: np.ndarray, out: np.ndarray, left: np.ndarray
) -> int:
    """The ASCII characters of the DEAP string of node ``codes`` in prefix order into ``out`` (uint8[_MOST_CHARS *
    len(codes)]; node ``c`` is written ``names[c, :lengths[c]]``); their count, or ``_NOT_A_CODE``,
    ``_NOT_ONE_TREE``, ``_LACKS_CHILDREN``. ``left`` (int64[len(codes) + 1] scratch) holds the children still to
    write of each open control node."""
    if len(codes) == 0:
        return _NOT_ONE_TREE
    if _bad_code(codes):
        return _NOT_A_CODE
    k = 0
    sp = 0
    for i in range(len(codes)):
        if i > 0 and sp == 0:
            return _NOT_ONE_TREE
        code = codes[i]
        for j in range(lengths[code]):
            out[k] = names[code, j]
            k += 1
        if ARITY[code]:
            out[k] = 40  # (
            k += 1
            left[sp] = ARITY[code]
            sp += 1
            continue
        while sp > 0:  # this subtree is done: close the nodes it completes, or go on to the next sibling
            left[sp - 1] -= 1
            if left[sp - 1]:
                out[k] = 44  # ,
                out[k + 1] = 32  # space
                k += 2
                break
            out[k] = 41  # )
            k += 1
            sp -= 1
    return k if sp == 0 else _LACKS_CHILDREN


def _edges(codes: list[int]) -> list[tuple[int, int]]:
    edges: list[tuple[int, int]] = []

    def walk(i: int) -> int:
        j = i + 1
        for _ in range(ARITY[codes[i]]):
            edges.append((i, j))
            j = walk(j)
        return j

    walk(0)
    return edges


def _label(code: int) -> str:
    name = NAMES[code]
    if name.startswith("Selector"):
        return "? Selector"
    if name.startswith("Sequence"):
        return "-> Sequence"
    return f"{name}: {DESCRIPTIONS[name]}"


def to_text(text: str) -> str:
    """An indented outline of the tree, one node per line (``?`` Selector, ``->`` Sequence)."""
    codes = parse(text)
    lines: list[str] = []

    def walk(i: int, depth: int) -> int:
        lines.append("  " * depth + _label(codes[i]))
        j = i + 1
        for _ in range(ARITY[codes[i]]):
            j = walk(j, depth + 1)
        return j

    walk(0, 0)
    return "\n".join(lines)


_ALL_CONDITIONS = CONDITIONS + FULLGAME_CONDITIONS


def to_dot(text: str, name: str = "BT") -> str:
    """Graphviz DOT source of the tree (controls as boxes, conditions as ellipses, actuators as rounded boxes)."""
    codes = parse(text)
    lines = [f"digraph {name} {{", "  node [fontname=Helvetica];"]
    for i, c in enumerate(codes):
        shape = "box" if ARITY[c] else ("ellipse" if NAMES[c] in _ALL_CONDITIONS else "box, style=rounded")
        lines.append(f'  n{i} [label="{_label(c)}", shape={shape}];')
    lines += [f"  n{a} -> n{b};" for a, b in _edges(codes)]
    lines.append("}")
    return "\n".join(lines)


def to_mermaid(text: str) -> str:
    """Mermaid ``flowchart TD`` source of the tree."""
    codes = parse(text)
    lines = ["flowchart TD"]
    for i, c in enumerate(codes):
        label = _label(c).replace('"', "'")
        lines.append(f'  n{i}["{label}"]' if ARITY[c] or NAMES[c] not in _ALL_CONDITIONS else f'  n{i}{{"{label}"}}')
    lines += [f"  n{a} --> n{b}" for a, b in _edges(codes)]
    return "\n".join(lines)
